"""The semi-interactive locomotion planner (paper §4.1, Algorithm 2), known goal.

``P ← IRRT(q_init, q_goal)`` on the character's bounding box (X, Y, θ) guided by a device,
with a human-like local method and distance — curvature-bounded Bézier curves whose
heading is their tangent (:mod:`hpp_irrt.steering.bezier`), and the forward-favouring
walking distance (:class:`~hpp_irrt.spaces.distances.ForwardDistance`) — then a shortcut
of the winding result (it stays a Bézier path); ``T_root ← PATH_TO_TRAJ(P)`` (TOPPRA under
the gait library's limits, following ``P`` exactly, θ included); ``T_anim ← ANIMATE(T_root)``
(whole-body walking of the ``human`` model).

Parts derived from the gait library's limits (``v_f``, ``v_b``, ``v_l`` m/s, ``ω`` rad/s):

- distance: ``ForwardDistance.from_speeds(v_f, v_b, v_l, ω)`` — rotation weight ``v_f/ω``,
  backward ``v_f/v_b``, lateral ``v_f/v_l`` (1.5 m/rad, 3, 5 with the default library);
- Bézier curvature bound ``ω / (½·v_f)``: the top turning rate at half the top speed
  (1.33 m⁻¹ by default), backward cost ``v_f/v_b``.

``plan_locomotion(problem, device)`` runs it all and returns a :class:`LocomotionResult`.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from typing import Any

from ..errors import ProblemError
from ..problem import Problem, load_problem
from .animation import Animation
from .gait_library import GaitLibrary, load_or_build
from .human import HumanModel
from .pipeline import AnimateOptions, animate
from .trajectory import LocomotionLimits, RootTrajectory, path_to_trajectory

log = logging.getLogger(__name__)


def walking_parts(limits: LocomotionLimits) -> tuple[dict[str, Any], dict[str, Any]]:
    """The steering and distance specs of a walker with these limits (module docstring)."""
    steering = {
        "kind": "bezier",
        "max_curvature": limits.angular_speed / (0.5 * limits.forward_speed),
        "backward_cost": limits.forward_speed / max(limits.backward_speed, 1e-9),
    }
    distance = {
        "kind": "forward",
        "rotation_weight": limits.forward_speed / limits.angular_speed,
        "backward": limits.forward_speed / max(limits.backward_speed, 1e-9),
        "lateral": limits.forward_speed / max(limits.lateral_speed, 1e-9),
    }
    return steering, distance


def walking_problem(
    name_or_path: str, limits: LocomotionLimits | None = None, **options: Any
) -> Problem:
    """Load a planar problem with the walking parts of :func:`walking_parts`."""
    steering, distance = walking_parts(limits or LocomotionLimits())
    problem = load_problem(name_or_path, steering=steering, distance=distance, **options)
    if problem.root_joint != "planar":
        raise ProblemError(
            f"{problem.name}: the semi-interactive locomotion planner plans the character's "
            f"bounding box in (x, y, θ): it needs a planar root joint, not {problem.root_joint!r}"
        )
    return problem


@dataclass
class LocomotionResult:
    """What Algorithm 2 produced: the session (tree, user log, record), the root path, the
    root trajectory and the whole-body animation (``None`` when not solved)."""

    session: Any
    path: Any
    trajectory: RootTrajectory | None
    animation: Animation | None
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def solved(self) -> bool:
        return self.path is not None


class SemiInteractivePlanner:
    """Algorithm 2 on ``problem`` (planar, with walking parts: :func:`walking_problem`)
    guided by ``device`` (a simulated user, a keyboard widget...).

    ``session`` (the :class:`~hpp_irrt.session.InteractiveSession` planning the root path)
    exists from construction, so a progress display or a stop button can reach its planner
    while :meth:`run` works.
    """

    def __init__(
        self,
        problem: Problem,
        device,
        *,
        seed: int = 0,
        library: GaitLibrary | None = None,
        human: HumanModel | None = None,
        options: AnimateOptions | None = None,
        **session_options: Any,
    ) -> None:
        from ..session import InteractiveSession

        if problem.root_joint != "planar":
            raise ProblemError(
                f"{problem.name}: locomotion needs a planar root joint, not {problem.root_joint!r}"
            )
        if problem.steering.kind != "bezier":
            log.warning(
                "%s plans with %s local paths: the walk follows them exactly (use "
                "walking_problem for the human-like Bézier curves and forward distance)",
                problem.name,
                problem.steering.kind,
            )
        self.problem = problem
        self.session = InteractiveSession(problem, device, seed=seed, **session_options)
        self.options = options if options is not None else AnimateOptions()
        self.human = human if human is not None else HumanModel()
        self.library = library if library is not None else load_or_build(human=self.human)

    def run(self, time_limit: float = 120.0) -> LocomotionResult:
        """Plan (until solved or ``time_limit`` s), shortcut, time and animate."""
        result = self.session.run(time_limit=time_limit)
        timings = {"planning": result.solution.stats.time, "shortcut": result.shortcut_time}
        if result.path is None:
            return LocomotionResult(result, None, None, None, timings)
        options, problem = self.options, self.problem
        start = time.perf_counter()
        limits = options.limits if options.limits is not None else self.library.limits
        trajectory = path_to_trajectory(result.path, limits, options.trajectory, problem=problem)
        timings["trajectory"] = time.perf_counter() - start
        start = time.perf_counter()
        animation = animate(trajectory, self.library, self.human, options, problem=problem)
        timings["animation"] = time.perf_counter() - start
        return LocomotionResult(result, result.path, trajectory, animation, timings)


def plan_locomotion(
    problem: Problem, device, *, time_limit: float = 120.0, **kwargs: Any
) -> LocomotionResult:
    """Algorithm 2 in one call: ``SemiInteractivePlanner(problem, device, **kwargs).run()``."""
    return SemiInteractivePlanner(problem, device, **kwargs).run(time_limit)
