"""``animate(path)``: PATH_TO_TRAJ then ANIMATE (paper §4, Algorithm 2, steps 2 and 3).

``T_root ← PATH_TO_TRAJ(P)`` turns the planar root path into a time-optimal trajectory under
the gait library's body-frame limits (:mod:`hpp_irrt.locomotion.trajectory`);
``T_anim ← ANIMATE(T_root)`` computes the whole-body frames
(:mod:`hpp_irrt.locomotion.controller`).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

from .animation import Animation
from .controller import ControllerOptions, LocomotionController
from .gait_library import GaitLibrary, load_or_build
from .human import HumanModel
from .trajectory import LocomotionLimits, RootTrajectory, TrajectoryOptions, path_to_trajectory

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class AnimateOptions:
    """Options of :func:`animate`: ``limits`` (default: the gait library's), the TOPPRA
    settings and the controller settings."""

    limits: LocomotionLimits | None = None
    trajectory: TrajectoryOptions = field(default_factory=TrajectoryOptions)
    controller: ControllerOptions = field(default_factory=ControllerOptions)


def animate(
    path: object,
    library: GaitLibrary | None = None,
    human: HumanModel | None = None,
    options: AnimateOptions | None = None,
    root_joint: str | None = None,
    controller: LocomotionController | None = None,
) -> Animation:
    """Walking animation of the ``human`` model along a planar root path.

    ``path``: a :class:`hpp_irrt.steering.Path` (its ``.waypoints``), an ``(N, 4)`` array of
    planar configurations ``[x, y, cos θ, sin θ]``, an ``(N, 3)`` array of ``(x, y, θ)``, an
    ``(N, 2)`` array of positions with ``root_joint="translation2d"`` (heading along the
    walking direction), or a :class:`RootTrajectory` already timed. ``library`` defaults to
    the cached procedural library (built on first use), ``human`` to example-robot-data's
    model. Pass ``controller`` to reuse one across calls.
    """
    options = options if options is not None else AnimateOptions()
    if controller is None:
        human = human if human is not None else HumanModel()
        library = library if library is not None else load_or_build(human=human)
        controller = LocomotionController(library, human, options.controller)
    if isinstance(path, RootTrajectory):
        trajectory = path
    else:
        limits = options.limits if options.limits is not None else controller.library.limits
        trajectory = path_to_trajectory(path, limits, options.trajectory, root_joint=root_joint)
    anim = controller.animate(trajectory)
    anim.trajectory_time = trajectory.compute_time
    return anim
