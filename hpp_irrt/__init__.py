"""hpp-irrt: interactive motion planning (Interactive-RRT) on Pinocchio and Coal.

The package reads like the pipeline: model → collision → steering → planner →
path / trajectory → animation → viewer.

>>> import hpp_irrt
>>> problem = hpp_irrt.load_problem("easy")
>>> solution = hpp_irrt.RRTConnect(problem, seed=0).solve(time_limit=5.0)
>>> solution.solved
True
"""

from .device_loop import DeviceLoopOptions
from .devices import Device, DeviceError, Dexterity, SimulatedUser, make_device
from .errors import ConfigurationError, HppIrrtError, ModelError, PlanningError, ProblemError
from .forces import ForceOptions, Forces
from .interaction import Feedback, StaticUser, UserState
from .model import RobotModel, Scene, load_robot, load_scene
from .optimizers import RandomShortcut, RandomShortcutOptions
from .planners import (
    IRRT,
    PLANNERS,
    RRT,
    Extension,
    IRRTOptions,
    Planner,
    PlannerStats,
    RRTConnect,
    RRTConnectOptions,
    RRTOptions,
    Solution,
)
from .planners.termination import ExternalStop, IterationLimit, TerminationCondition, TimeLimit
from .planners.tree import Tree
from .problem import Problem, load_problem, shipped_problems
from .records import Record, RecordError, RunRecord, SessionRecord, SessionRecordError
from .run import make_planner, plan
from .sampling import SamplingOptions
from .session import InteractiveSession, SessionResult, replay
from .spaces.configuration_space import ConfigurationSpace
from .steering import SteeringMethod, StraightSteering
from .steering.path import Path
from .validation.collision import CollisionChecker
from .validation.continuous import ContinuousPathValidation
from .validation.discretized import DiscretizedPathValidation, certified_margin

__version__ = "0.1.0"

# The locomotion stack imports TOPPRA (~0.7 s): loaded on first use.
_LOCOMOTION = {
    "Animation": "Animation",
    "LocomotionController": "LocomotionController",
    "LocomotionLimits": "LocomotionLimits",
    "animate": "animate",
    "path_to_trajectory": "path_to_trajectory",
    "load_gait_library": "load_or_build",
    "InteractiveLocomotion": "InteractiveLocomotion",
}


def __getattr__(name: str):
    if name in _LOCOMOTION:
        from . import locomotion

        return getattr(locomotion, _LOCOMOTION[name])
    raise AttributeError(f"module 'hpp_irrt' has no attribute {name!r}")


__all__ = [
    "IRRT",
    "Animation",
    "Device",
    "DeviceError",
    "DeviceLoopOptions",
    "Dexterity",
    "Feedback",
    "ForceOptions",
    "Forces",
    "IRRTOptions",
    "InteractiveSession",
    "LocomotionController",
    "LocomotionLimits",
    "SamplingOptions",
    "SessionRecord",
    "SessionRecordError",
    "SessionResult",
    "SimulatedUser",
    "StaticUser",
    "UserState",
    "animate",
    "load_gait_library",
    "make_device",
    "path_to_trajectory",
    "replay",
    "PLANNERS",
    "RRT",
    "CollisionChecker",
    "ConfigurationError",
    "ConfigurationSpace",
    "ContinuousPathValidation",
    "DiscretizedPathValidation",
    "Extension",
    "ExternalStop",
    "HppIrrtError",
    "IterationLimit",
    "ModelError",
    "Path",
    "Planner",
    "PlannerStats",
    "PlanningError",
    "Problem",
    "ProblemError",
    "RRTConnect",
    "RRTConnectOptions",
    "RRTOptions",
    "RandomShortcut",
    "RandomShortcutOptions",
    "Record",
    "RecordError",
    "RobotModel",
    "RunRecord",
    "Scene",
    "SteeringMethod",
    "StraightSteering",
    "TerminationCondition",
    "TimeLimit",
    "Solution",
    "Tree",
    "certified_margin",
    "load_problem",
    "load_robot",
    "load_scene",
    "make_planner",
    "plan",
    "shipped_problems",
]
