"""hpp-irrt: interactive motion planning (Interactive-RRT) on Pinocchio and Coal.

The package reads like the pipeline: model → collision → steering → planner →
path / trajectory → animation → viewer.

>>> import hpp_irrt
>>> problem = hpp_irrt.load_problem("easy")
>>> solution = hpp_irrt.RRTConnect(problem, seed=0).solve(time_limit=5.0)
>>> solution.solved
True
"""

from .collision import CollisionChecker
from .configuration_space import ConfigurationSpace
from .errors import ConfigurationError, HppIrrtError, ModelError, PlanningError, ProblemError
from .model import RobotModel, Scene, load_robot, load_scene
from .optimizers import RandomShortcut, RandomShortcutOptions
from .path import Path
from .path_validation import DiscretizedPathValidation, certified_margin
from .planners import PLANNERS, RRT, Extension, Planner, PlannerStats, RRTConnect, RRTConnectOptions, RRTOptions, Solution
from .problem import Problem, load_problem, shipped_problems
from .run import RunRecord, make_planner, plan
from .steering import SteeringMethod, StraightSteering
from .termination import ExternalStop, IterationLimit, TerminationCondition, TimeLimit
from .tree import Tree

__version__ = "0.1.0"

__all__ = [
    "PLANNERS",
    "RRT",
    "CollisionChecker",
    "ConfigurationError",
    "ConfigurationSpace",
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
    "RobotModel",
    "RunRecord",
    "Scene",
    "SteeringMethod",
    "StraightSteering",
    "TerminationCondition",
    "TimeLimit",
    "Tree",
    "certified_margin",
    "load_problem",
    "load_robot",
    "load_scene",
    "make_planner",
    "plan",
    "shipped_problems",
]
