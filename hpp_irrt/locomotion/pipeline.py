"""``animate(path)``: PATH_TO_TRAJ then ANIMATE (paper §4, Algorithm 2, steps 2 and 3).

``T_root ← PATH_TO_TRAJ(P)`` turns the planar root path into a time-optimal trajectory under
the gait library's body-frame limits (:mod:`hpp_irrt.locomotion.trajectory`);
``T_anim ← ANIMATE(T_root)`` computes the whole-body frames
(:mod:`hpp_irrt.locomotion.controller`), whose root is that trajectory's.

Given the ``problem`` the path was planned in, ``animate`` first refuses a root path (or a
timed root trajectory) that is not collision free in its scene, naming the first colliding
waypoint, and PATH_TO_TRAJ checks its corner blends against the scene.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from .animation import Animation
from .controller import ControllerOptions, LocomotionController
from .errors import RootPathError
from .gait_library import GaitLibrary, load_or_build
from .human import HumanModel
from .root_path import (
    RootPathOptions,
    SampledCurve,
    check_root_path,
    refuse_collisions,
    robot_radius,
    samples_by_displacement,
)
from .trajectory import LocomotionLimits, RootTrajectory, TrajectoryOptions, path_to_trajectory

if TYPE_CHECKING:  # pragma: no cover
    from ..problem import Problem

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class AnimateOptions:
    """Options of :func:`animate`: ``limits`` (default: the gait library's), the TOPPRA
    settings and the controller settings."""

    limits: LocomotionLimits | None = None
    trajectory: TrajectoryOptions = field(default_factory=TrajectoryOptions)
    controller: ControllerOptions = field(default_factory=ControllerOptions)


def check_trajectory(
    trajectory: RootTrajectory, problem: Problem, options: RootPathOptions | None = None
) -> None:
    """Refuse a timed root trajectory that is not collision free in ``problem``'s scene
    (samples at most ``options.blend.check_step`` of robot-point displacement apart)."""
    options = options if options is not None else RootPathOptions()
    step = options.blend.check_step
    times, _ = samples_by_displacement(trajectory, trajectory.duration, step, robot_radius(problem))
    nq = problem.space.nq

    def configure(t: np.ndarray) -> np.ndarray:
        return trajectory(t)[:, :2] if nq == 2 else trajectory.configurations(t)

    configurations = configure(times)
    if configurations.shape[1] != nq:
        raise RootPathError(
            f"root trajectory configurations have nq {configurations.shape[1]}, the problem's "
            f"space {nq}"
        )
    refuse_collisions(
        problem,
        configurations,
        step,
        lambda i: f"root trajectory at t = {times[i]:.3f} s",
        SampledCurve(configure, trajectory, robot_radius(problem)),
        times,
    )


def animate(
    path: object,
    library: GaitLibrary | None = None,
    human: HumanModel | None = None,
    options: AnimateOptions | None = None,
    root_joint: str | None = None,
    controller: LocomotionController | None = None,
    problem: Problem | None = None,
) -> Animation:
    """Walking animation of the ``human`` model along a planar root path.

    ``path``: a :class:`hpp_irrt.steering.Path`, an ``(N, 4)`` array of planar configurations
    ``[x, y, cos θ, sin θ]``, an ``(N, 3)`` array of ``(x, y, θ)``, an ``(N, 2)`` array of
    positions with ``root_joint="translation2d"`` (heading along the walking direction), or
    a :class:`RootTrajectory` already timed. ``library`` defaults to the cached procedural
    library (built on first use), ``human`` to example-robot-data's model. Pass
    ``controller`` to reuse one across calls. With ``problem`` (the one the path was planned
    in; its root joint is the default ``root_joint``), a root path or trajectory that is not
    collision free in its scene is refused with a :class:`RootPathError` naming the first
    colliding waypoint, and corner blends are checked against the scene.
    """
    options = options if options is not None else AnimateOptions()
    if problem is not None and root_joint is None:
        root_joint = getattr(problem, "root_joint", None)
    if controller is None:
        human = human if human is not None else HumanModel()
        library = library if library is not None else load_or_build(human=human)
        controller = LocomotionController(library, human, options.controller)
    if isinstance(path, RootTrajectory):
        if problem is not None:
            check_trajectory(path, problem, options.trajectory.path)
        trajectory = path
    else:
        if problem is not None:
            check_root_path(path, problem, root_joint, options.trajectory.path)
        limits = options.limits if options.limits is not None else controller.library.limits
        trajectory = path_to_trajectory(
            path, limits, options.trajectory, root_joint=root_joint, problem=problem
        )
    anim = controller.animate(trajectory)
    anim.trajectory_time = trajectory.compute_time
    return anim
