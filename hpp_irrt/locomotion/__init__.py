"""Locomotion of the virtual character (paper §4): gait sample library, PATH_TO_TRAJ
(TOPPRA), the (v, ω, v_l) locomotion controller (ANIMATE) and its measures.

Typical use::

    from hpp_irrt.locomotion import animate
    anim = animate(path)          # Path, (N, 4) planar configurations or (N, 3) (x, y, θ)
    anim.save_html("walk.html")

The interactive planner (Algorithm 3: the character follows a target the user moves)::

    from hpp_irrt.locomotion import InteractiveLocomotion
    from hpp_irrt.locomotion.semi_interactive import walking_problem
    session = InteractiveLocomotion(walking_problem("apartment"), "simulated", seed=0)
    session.run(60.0)
    session.save_html("live.html")
"""

from __future__ import annotations

from .animation import Animation, Footstep
from .controller import ControllerOptions, LocomotionController
from .errors import (
    GaitLibraryError,
    HumanModelError,
    LocomotionError,
    RootPathError,
    TrajectoryError,
)
from .gait_library import (
    ControlGrid,
    GaitLibrary,
    GaitSample,
    GaitSampleSource,
    ProceduralGaitSource,
    load_or_build,
)
from .gait_model import GaitModelParameters, ProceduralGait
from .human import HumanModel
from .interactive import InteractiveLocomotion, InteractiveOptions
from .metrics import StanceSlip, stance_slip
from .pipeline import AnimateOptions, animate
from .root_path import RootPathOptions
from .trajectory import LocomotionLimits, RootTrajectory, TrajectoryOptions, path_to_trajectory

__all__ = [
    "AnimateOptions",
    "Animation",
    "ControlGrid",
    "ControllerOptions",
    "Footstep",
    "GaitLibrary",
    "GaitLibraryError",
    "GaitModelParameters",
    "GaitSample",
    "GaitSampleSource",
    "HumanModel",
    "HumanModelError",
    "InteractiveLocomotion",
    "InteractiveOptions",
    "LocomotionController",
    "LocomotionError",
    "LocomotionLimits",
    "ProceduralGait",
    "ProceduralGaitSource",
    "RootPathError",
    "RootPathOptions",
    "RootTrajectory",
    "StanceSlip",
    "TrajectoryError",
    "TrajectoryOptions",
    "animate",
    "load_or_build",
    "path_to_trajectory",
    "stance_slip",
]
