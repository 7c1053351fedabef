"""The interactive locomotion planner (paper §4.2, Algorithm 3): the character follows the user.

There is no goal: the user moves a target with a device and the character walks after it::

    loop:  P_linear ← IRRT(q_pv)           goal-less IRRT on the position (x, y), straight edges
           P_opt    ← BEZIER_OPTIMIZER     curvature-bounded Bézier curves, heading = tangent
           T_root   ← PATH_TO_TRAJ         TOPPRA, starting at the character's current speed
           T_anim   ← ANIMATE              gait phase and stance feet continued
           q_pv     ← PLAY(T_anim)         streamed at the animation's frame rate

Constant cost per iteration
    The paper regenerates the animation of the whole path at every iteration, so an
    iteration costs more and more as the walk gets longer. Here an iteration plans, times
    and animates only a new *segment*; what was played is kept:

    - the tree (:class:`~hpp_irrt.planners.target_irrt.TargetIRRT`) follows the character
      (re-rooted at the join, pruned to a node budget), grown for ``plan_budget`` seconds;
    - the Bézier optimiser (:mod:`.bezier_optimizer`) and TOPPRA see the first
      ``path_horizon`` metres of the way only — more than the braking distance plus what
      one period walks at top speed, so the part played before the next iteration is what
      a time-optimal walk along the whole way would do;
    - the animation (:mod:`.continuation`) makes the ``period`` seconds of frames up to the
      next join, from the gait state the frames already made leave.

Replanning horizon and the join
    Iteration ``k`` runs while the frames up to the *commit time* ``c_k`` (``horizon``
    seconds ahead of the play cursor) are already made. It reads the user's target,
    resolves it (:mod:`.position_space`: clamped to the bounds, moved out of obstacles to the
    nearest free position), and takes over the root motion at the *join*: the first instant
    at or after ``c_k`` where the character walks forward or stands
    (:meth:`~.timeline.RootTimeline.join_state`; inside a turn in place, its end). The new
    segment starts there, at the root configuration (position and heading) and the forward
    speed the timeline has then: the Bézier path leaves along the heading, and TOPPRA starts
    the section at that speed (``start_speed``) — position, heading and velocity are
    continuous (the turning rate may change with the curvature of the new curve). The
    animation continues the gait phase and keeps the frozen stance-foot anchors, so feet
    neither jump nor slide across segments. When the new way cannot start along the
    heading (the target went behind the character) or TOPPRA cannot start at that speed,
    the character brakes along the path it was walking and the next iteration starts from
    rest, turning in place. Each iteration then makes ``period`` seconds of frames, and the
    next one runs ``period`` later.

Stopping
    The character stops standing when the target stops (it arrives, the gait settles into
    double support), when no free position is near the target, when the device is silent
    for ``silence_timeout`` seconds or disconnects (the session says so in its events and
    ends once the character stands), and at the end of :meth:`InteractiveLocomotion.run`.

Faults
    A NaN target is ignored (the last good one is kept) and reported; a target that jumps
    farther than ``max_jump`` in one sample is held back one iteration and accepted only if
    the next sample confirms it (a one-sample glitch is dropped); Ctrl-C ends the run at
    once and keeps everything played (the CLI then writes the partial record and HTML).
"""

from __future__ import annotations

import json
import logging
import threading
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path as FilePath
from typing import Any

import numpy as np

from ..devices.base import Device
from ..devices.errors import DeviceDisconnected
from ..errors import ConfigurationError, HppIrrtError
from ..interaction import Feedback, UserState
from ..planners.target_irrt import TargetIRRT, TargetIRRTOptions
from ..problem import Problem
from ..steering.path import Path
from .animation import Animation, Footstep
from .bezier_optimizer import BezierOptimizer, BezierOptimizerOptions
from .continuation import FrameBlock, IncrementalAnimator
from .controller import LocomotionController
from .errors import TrajectoryError
from .gait_library import GaitLibrary, load_or_build
from .human import HumanModel
from .pipeline import AnimateOptions
from .position_space import ResolvedTarget, TargetResolver, position_problem
from .root_path import BlendOptions, RootPathOptions, from_planar
from .timeline import JoinState, RootTimeline
from .trajectory import LocomotionLimits, TrajectoryOptions, path_to_trajectory
from .way import Way

log = logging.getLogger(__name__)


def live_animate_options() -> AnimateOptions:
    """The PATH_TO_TRAJ settings of live segments: TOPPRA grid points every 5 cm (a segment
    is timed at every iteration), blends at most 0.25 m on each side of a corner, certified
    by samples 5 mm of robot motion apart checked with a 2.5 mm margin."""
    return AnimateOptions(
        trajectory=TrajectoryOptions(
            grid_spacing=0.05,
            piece_gridpoints=6,
            min_gridpoints=20,
            path=RootPathOptions(blend=BlendOptions(radius=0.25, check_step=0.005)),
        )
    )


@dataclass(frozen=True)
class InteractiveOptions:
    """Options of :class:`InteractiveLocomotion` (module docstring).

    Attributes:
        period: replanning period, s of played time (rounded to whole frames).
        horizon: the commit time lies this far ahead of the play cursor (s): the time an
            iteration may take before its frames are needed (≥ ``period``).
        plan_budget: seconds of tree growth per iteration (once the tree reaches the goal).
        search_budget: seconds of tree growth per iteration while the goal is not reached.
        plan_steps, search_steps: the same budgets in planner steps, on a virtual clock (so
            that a scripted session does not depend on the machine's load).
        search_time: session time (s) the tree searches for a way to a new goal before the
            character walks to the node nearest to it (the goal may be unreachable); in the
            meantime it goes on with what it was doing.
        path_horizon: metres of way optimised and timed per iteration.
        goal_tolerance: a standing character closer than this to the goal (m) stays, one
            walking to within it goes on, and a goal that moves less than this (a hand's
            tremor) does not move the character's goal.
        join_speed: below this forward speed (m/s) a walking character is not joined
            (the join moves to where it stands).
        silence_timeout: s without a device sample after which the character stops.
        max_jump: a target farther than this (m) from the last one in one sample must be
            confirmed by the next sample.
        position_resolution: validation resolution of the 2-D planner (m).
        realtime: pace iterations on the wall clock (live sessions); otherwise on a virtual
            clock (each iteration exactly ``period`` of session time: scripted sessions,
            tests, benchmarks).
        planner, optimizer, animate: the parts' options.
    """

    period: float = 0.2
    horizon: float = 0.4
    plan_budget: float = 0.006
    search_budget: float = 0.015
    plan_steps: int = 2
    search_steps: int = 4
    search_time: float = 1.5
    path_horizon: float = 3.0
    goal_tolerance: float = 0.04
    join_speed: float = 0.05
    silence_timeout: float = 1.0
    max_jump: float = 2.0
    position_resolution: float = 0.04
    realtime: bool = False
    planner: TargetIRRTOptions = field(default_factory=TargetIRRTOptions)
    optimizer: BezierOptimizerOptions = field(
        default_factory=lambda: BezierOptimizerOptions(horizon=2.0)
    )
    animate: AnimateOptions = field(default_factory=live_animate_options)

    def __post_init__(self) -> None:
        names = ("period", "plan_budget", "search_budget", "path_horizon", "silence_timeout")
        for name in (*names, "max_jump"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ConfigurationError(f"InteractiveOptions.{name} must be > 0, got {value}")
        if not self.horizon >= self.period:
            raise ConfigurationError(
                f"InteractiveOptions.horizon ({self.horizon} s) must be >= period "
                f"({self.period} s): the frames of an iteration are needed one period later"
            )


@dataclass
class SessionEvent:
    """Something the session reports: session time, kind, message."""

    t: float
    kind: str
    message: str


@dataclass
class IterationRecord:
    """One iteration: play time, join time, what it did, and its timings (s)."""

    t: float
    join: float
    action: str
    latency: float
    timings: dict[str, float]
    nodes: int = 0
    cpu: float = 0.0  # the thread's CPU time (s): the latency without waiting for a core


class _GoalFeed:
    """The planner's user: the resolved goal as the user's configuration (``Fu`` from its
    motion), the planner's pseudo-forces kept for the viewer."""

    def __init__(self) -> None:
        self.state: UserState | None = None
        self.feedback: Feedback | None = None

    def update(self, t: float, goal: np.ndarray, before: np.ndarray, moving: bool) -> None:
        self.state = UserState(t, goal.copy(), before.copy(), 1.0 if moving else 0.0)

    def user_state(self, step: int) -> UserState | None:
        return self.state

    def publish(self, feedback: Feedback) -> None:
        self.feedback = feedback


@dataclass
class InteractiveResult:
    """What a run did: why it ended, the session time played, iterations, events."""

    termination: str
    duration: float
    iterations: int
    distance: float
    events: list[SessionEvent]


class InteractiveLocomotion:
    """Algorithm 3 on a planar ``problem`` (the character's bounding box) guided by
    ``device`` (a 2-D position device: :func:`make_target_device`).

    Args:
        problem: planar problem (e.g. ``walking_problem("apartment")``).
        device: gives the user's target, configurations of :attr:`position` (x, y).
        seed: seed of the session's generator (planner seeds are drawn from it).
        options: :class:`InteractiveOptions`.
        library, human: the gait library and the human model (default: cached ones).
        start: the character's start configuration (default: the problem's start).
        view: a live view (:class:`~hpp_irrt.locomotion.live_view.LiveView`) fed with
            every block of frames, the target and the segment being walked.

    Raises:
        ProblemError: not a planar problem; ConfigurationError: the character starts in
            collision (naming the pair), or has no room to turn there.
    """

    def __init__(
        self,
        problem: Problem,
        device: Device | str,
        *,
        seed: int = 0,
        options: InteractiveOptions | None = None,
        library: GaitLibrary | None = None,
        human: HumanModel | None = None,
        start: np.ndarray | None = None,
        view: Any = None,
        **device_options: Any,
    ) -> None:
        self.options = options if options is not None else InteractiveOptions()
        self.problem = problem
        q0 = problem.q_start if start is None else problem.check_query(start, "start")
        self.position = position_problem(problem, self.options.position_resolution)
        self.position.check_query(q0[:2], "start position")
        if isinstance(device, str):
            device = make_target_device(device, self.position, seed, q0=q0[:2], **device_options)
        if device.nq != 2:
            raise ConfigurationError(
                f"the interactive locomotion planner needs a device giving positions (x, y); "
                f"device {device.name!r} gives configurations of {device.nq} values (give its "
                "kind, or make it with make_target_device(kind, position_problem(problem)))"
            )
        self.device = device
        self.seed = seed
        self.rng = np.random.default_rng(seed)
        self.human = human if human is not None else HumanModel()
        self.library = library if library is not None else load_or_build(human=self.human)
        animate = self.options.animate
        self.limits: LocomotionLimits = (
            animate.limits if animate.limits is not None else self.library.limits
        )
        self.controller = LocomotionController(self.library, self.human, animate.controller)
        self.fps = float(self.controller.options.fps)
        self.period_frames = max(1, int(round(self.options.period * self.fps)))
        self.horizon_frames = max(self.period_frames, int(round(self.options.horizon * self.fps)))
        self.resolver = TargetResolver(self.position)
        self.optimizer = BezierOptimizer(
            problem,
            self.position,
            replace(self.options.optimizer, horizon=self.options.path_horizon),
        )
        self.resolver.prepare()
        self.way = Way(self.position)
        self.feed = _GoalFeed()
        self.planner = TargetIRRT(
            self.position,
            self.options.planner,
            int(self.rng.integers(2**31)),
            user=self.feed,
        )
        self.view = view
        self.q0 = np.asarray(q0, dtype=float)
        self._stop = threading.Event()
        self._reset()

    # -- state -------------------------------------------------------------------------------
    def _reset(self) -> None:
        pose0 = from_planar(self.q0[None])[0]
        self.timeline = RootTimeline(pose0)
        self.animator = IncrementalAnimator(self.controller)
        self.blocks: list[FrameBlock] = []
        self.iterations: list[IterationRecord] = []
        self.targets: list[tuple[float, np.ndarray, np.ndarray | None, str]] = []
        self.events: list[SessionEvent] = []
        self.goal: np.ndarray | None = None
        self.resolved: ResolvedTarget | None = None
        self._target: np.ndarray | None = None
        self._pending: np.ndarray | None = None
        self._last_sample = 0.0
        self._silent = False
        self._search_since: float | None = None
        self.disconnected = False
        self.termination = ""
        self.segment: Path | None = None
        if hasattr(self, "way"):
            self.way.clear()
        self.planner.query = self.planner.problem.make_query(self.q0[:2])
        self.planner.start_solve()

    @property
    def time(self) -> float:
        """Session time of the frames made so far (s)."""
        return self.animator.state.frame / self.fps

    def event(self, t: float, kind: str, message: str) -> None:
        self.events.append(SessionEvent(float(t), kind, message))
        log.info("t = %.2f s: %s: %s", t, kind, message)

    def stop(self) -> None:
        """Make a running :meth:`run` bring the character to rest and return (any thread)."""
        self._stop.set()

    # -- in the background (notebooks) ----------------------------------------------------------
    def start(self, duration: float, settle: bool = True) -> None:
        """:meth:`run` in a background thread: returns at once, so that the kernel stays
        free for the widget's events; :meth:`stop` ends it, :meth:`wait` joins it."""
        if self.running:
            raise HppIrrtError("the session is already running: stop() or wait() first")
        self._result = None
        self._error: BaseException | None = None

        def target() -> None:
            try:
                self._result = self.run(duration, settle)
            except BaseException as exc:  # noqa: BLE001 - handed to wait()
                self._error = exc

        self._thread = threading.Thread(target=target, name="hpp-irrt-locomotion", daemon=True)
        self._thread.start()

    @property
    def running(self) -> bool:
        thread = getattr(self, "_thread", None)
        return thread is not None and thread.is_alive()

    def wait(self, timeout: float | None = None) -> InteractiveResult:
        """Wait for a session started by :meth:`start`; its result (or its error raised).
        Interrupting the wait (Ctrl-C, the kernel's ■) stops the session too."""
        thread = getattr(self, "_thread", None)
        if thread is None:
            raise HppIrrtError("no session was started in the background: call start() first")
        try:
            thread.join(timeout)
        except KeyboardInterrupt:
            self.stop()
            thread.join()
        if self._error is not None:
            raise self._error
        if self._result is None:
            raise HppIrrtError(f"the session is still running after {timeout} s")
        return self._result

    def status(self) -> str:
        """One line: session time, distance walked, iterations, last action, target."""
        last = self.iterations[-1].action if self.iterations else "-"
        target = "-" if self.resolved is None else np.round(self.resolved.target, 2).tolist()
        return (
            f"{'running' if self.running else 'stopped'}: {self.time:.1f} s, "
            f"{self.distance:.1f} m walked, {len(self.iterations)} iterations, last {last}, "
            f"target {target}"
        )

    # -- the user's target -------------------------------------------------------------------
    def _read_target(self, t: float) -> None:
        """Read the device at play time ``t``; update the target (faults: module docstring)."""
        try:
            sample = self.device.poll(t)
        except DeviceDisconnected as exc:
            if not self.disconnected:
                self.disconnected = True
                self.event(t, "disconnected", f"device {self.device.name!r}: {exc}")
            return
        if sample is None:
            if not self._silent and t - self._last_sample > self.options.silence_timeout:
                self._silent = True
                self.event(
                    t,
                    "silent",
                    f"no sample from device {self.device.name!r} for "
                    f"{t - self._last_sample:.2f} s: the character stops",
                )
            return
        self._last_sample = t
        if self._silent:
            self._silent = False
            self.event(t, "resumed", f"device {self.device.name!r} sends again")
        xy = np.asarray(sample.q, dtype=float).reshape(-1)
        if xy.shape != (2,) or not np.all(np.isfinite(xy)):
            self.event(t, "bad target", f"target {xy.tolist()} ignored (not 2 finite values)")
            return
        if self._target is not None:
            jump = float(np.linalg.norm(xy - self._target))
            if jump > self.options.max_jump:
                pending = self._pending
                if pending is None or np.linalg.norm(xy - pending) > self.options.max_jump:
                    self._pending = xy
                    self.event(
                        t,
                        "target jump",
                        f"target jumped {jump:.2f} m in one sample to {np.round(xy, 3).tolist()}"
                        ": waiting for the next sample to confirm it",
                    )
                    return
                self.event(t, "target jump", "confirmed by the next sample: accepted")
            elif self._pending is not None:
                self.event(t, "target jump", "not confirmed: the jump was dropped")
        self._pending = None
        self._target = xy

    def _resolve(self, t: float) -> np.ndarray | None:
        if self._target is None:
            return None
        resolved = self.resolver.resolve(self._target)
        previous = self.resolved
        self.resolved = resolved
        if previous is None or previous.status != resolved.status:
            if resolved.status == "in collision":
                self.event(
                    t,
                    "target in collision",
                    f"target {np.round(resolved.target, 3).tolist()} is in "
                    f"{resolved.obstacle}: going to the nearest free position "
                    f"{np.round(resolved.goal, 3).tolist()} ({resolved.moved:.2f} m away)",
                )
            elif resolved.status == "no free position":
                self.event(t, "unreachable", f"no free position near the target ({resolved})")
            elif resolved.status == "out of bounds":
                self.event(t, "out of bounds", "target clamped into the bounds")
        self.targets.append((t, resolved.target.copy(), resolved.goal, resolved.status))
        return resolved.goal

    # -- one iteration -----------------------------------------------------------------------
    def _brake(self, join: JoinState) -> bool:
        """Brake to rest along the path being walked (True if a braking segment was added)."""
        if join.at_rest or join.piece < 0:
            return False
        piece = self.timeline.pieces[join.piece]
        path = piece.path
        if path is None or join.speed <= 0.0:
            return False
        s = float(piece.trajectory.path_parameter(np.array([join.tau]))[0])
        decel = self.limits.forward_acceleration * self.options.animate.trajectory.safety
        length = 1.2 * join.speed**2 / (2 * decel) + 0.05
        while True:
            end = min(s + length, path.length)
            try:
                brake = path.extract(s, end)
                trajectory = path_to_trajectory(
                    brake,
                    self.limits,
                    self.options.animate.trajectory,
                    problem=self.problem,
                    start_speed=join.speed,
                )
            except (TrajectoryError, HppIrrtError, ValueError):
                if end >= path.length:
                    return False
                length *= 1.5
                continue
            self.timeline.add(join.t, trajectory, brake)
            self.segment = brake
            return True

    def _way(self, join: JoinState, goal: np.ndarray) -> tuple[np.ndarray | None, str]:
        """The way to ``goal`` from the join (repaired, or from the tree), and what it is:
        ``"walk"`` (to the goal), ``"walk (nearest)"`` (to the node nearest to it, once the
        tree searched ``search_time`` s in vain), ``"search"`` (no way yet)."""
        start = join.q[:2]
        repaired = self.way.repair(start, goal)
        if repaired is not None:
            self._search_since = None
            return repaired, "walk"
        planner, opt = self.planner, self.options
        planner.reroot(start)
        planner.set_target(goal)
        reached = planner.reached
        if opt.realtime:
            path = planner.plan(opt.plan_budget if reached else opt.search_budget)
        else:  # a virtual clock: budgets in steps, so that a session is reproducible
            path = planner.plan(np.inf, opt.plan_steps if reached else opt.search_steps)
        if planner.reached:
            self._search_since = None
            return self.way.set(path.waypoints), "walk"
        if self._search_since is None:
            self._search_since = join.t
        if join.t - self._search_since < opt.search_time:
            return None, "search"
        self.way.clear()
        return self.way.taut(path.waypoints), "walk (nearest)"

    def _progress(self, join: JoinState, goal: np.ndarray) -> bool:
        """Whether the trajectory being walked ends nearer to ``goal`` than the join."""
        if join.piece < 0:
            return False
        piece = self.timeline.pieces[join.piece]
        end = piece.trajectory(np.array([piece.trajectory.duration]))[0, :2]
        return bool(np.linalg.norm(end - goal) < np.linalg.norm(join.q[:2] - goal) - 0.05)

    def _arriving(self, join: JoinState, goal: np.ndarray) -> bool:
        """Whether the trajectory being walked ends at the goal (within the tolerance)."""
        if join.piece < 0:
            return False
        piece = self.timeline.pieces[join.piece]
        end = piece.trajectory(np.array([piece.trajectory.duration]))[0, :2]
        return bool(np.linalg.norm(end - goal) <= self.options.goal_tolerance)

    def _ahead(self, join: JoinState, goal: np.ndarray) -> bool:
        """Whether the trajectory being walked was planned to this goal and still leads far
        enough ahead for the next iteration to join it at speed (then nothing is planned
        again): its remaining length covers a period of walking and the braking distance."""
        if join.piece < 0:
            return False
        piece = self.timeline.pieces[join.piece]
        if piece.goal is None or not np.array_equal(piece.goal, goal):
            return False
        s = piece.trajectory.path_parameter(np.array([join.tau, piece.trajectory.duration]))
        v = max(join.speed, 0.0)
        decel = self.limits.forward_acceleration * self.options.animate.trajectory.safety
        needed = v * self.options.period + 1.2 * v * v / (2 * decel) + 0.1
        return bool(s[1] - s[0] >= needed)

    def _cannot_start(self, join: JoinState, goal: np.ndarray) -> str:
        """The new segment cannot start from the join: go on with the trajectory being
        walked if it brings the character nearer to the goal, else brake."""
        if self._progress(join, goal):
            return "keep"
        return "brake" if self._brake(join) else "keep"

    def _walk(self, join: JoinState, goal: np.ndarray, timings: dict[str, float]) -> str:
        """Plan, optimise and time the segment from ``join`` toward ``goal``."""
        start = time.perf_counter()
        polyline, action = self._way(join, goal)
        timings["plan"] = time.perf_counter() - start
        if polyline is None:
            return action
        if len(polyline) < 2 or np.linalg.norm(polyline[-1] - polyline[0]) < 1e-3:
            return "stay" if join.at_rest else ("brake" if self._brake(join) else "keep")
        start = time.perf_counter()
        moving = join.speed > 0.0 and not join.at_rest
        result = self.optimizer.optimize(join.q, polyline, moving)
        timings["optimize"] = time.perf_counter() - start
        if result is None or len(result.path) < 2:
            return self._cannot_start(join, goal)
        start = time.perf_counter()
        try:
            trajectory = path_to_trajectory(
                result.path,
                self.limits,
                self.options.animate.trajectory,
                problem=self.problem,
                start_speed=join.speed if moving else 0.0,
            )
        except TrajectoryError as exc:
            timings["trajectory"] = time.perf_counter() - start
            log.debug("no trajectory from %.3f m/s (%s)", join.speed, exc)
            return self._cannot_start(join, goal)
        timings["trajectory"] = time.perf_counter() - start
        self.timeline.add(join.t, trajectory, result.path, goal)
        self.segment = result.path
        return action

    def _iteration(self, t: float, stopping: bool) -> IterationRecord:
        """One iteration at play time ``t`` (see the module docstring)."""
        t0, cpu0 = time.perf_counter(), time.thread_time()
        timings: dict[str, float] = {}
        if not stopping:
            self._read_target(t)
        timings["read"] = time.perf_counter() - t0
        start = time.perf_counter()
        goal = None if (stopping or self._silent or self.disconnected) else self._resolve(t)
        timings["resolve"] = time.perf_counter() - start
        commit = self.animator.state.frame / self.fps
        join = self.timeline.join_state(commit, self.options.join_speed)
        if goal is None:
            action = "brake" if self._brake(join) else ("stand" if join.at_rest else "keep")
        else:
            tolerance = self.options.goal_tolerance
            if self.goal is not None and np.linalg.norm(goal - self.goal) <= tolerance:
                goal = self.goal  # a goal jittering within the tolerance does not move
            before = self.goal if self.goal is not None else goal
            self.feed.update(t, goal, before, bool(np.linalg.norm(goal - before) > 0.0))
            self.goal = goal
            if np.linalg.norm(goal - join.q[:2]) <= tolerance and join.at_rest:
                action = "stand"
            elif self._arriving(join, goal) or self._ahead(join, goal):
                action = "keep"
            else:
                action = self._walk(join, goal, timings)
        start = time.perf_counter()
        block = self.animator.advance(self.timeline, self.period_frames)
        self.blocks.append(block)
        self.timeline.prune(commit - 1.0)
        timings["animate"] = time.perf_counter() - start
        record = IterationRecord(
            float(t),
            float(join.t),
            action,
            time.perf_counter() - t0,
            timings,
            len(self.planner.trees[0]) if self.planner.trees else 0,
            time.thread_time() - cpu0,
        )
        self.iterations.append(record)
        if self.view is not None:
            self.view.update(self, block)
        return record

    def _standing(self) -> bool:
        """Whether the last block of frames stands still: no root motion, both feet on the
        floor, the gait phase stopped (the settling is over)."""
        if not self.blocks or self.time < self.timeline.motion_end:
            return False
        last = self.blocks[-1]
        return bool(
            not np.abs(last.controls).any() and last.contacts.all() and np.ptp(last.phase) == 0
        )

    # -- the session ---------------------------------------------------------------------------
    def run(self, duration: float, settle: bool = True) -> InteractiveResult:
        """Run the session for ``duration`` s of played time (or until :meth:`stop`, a
        disconnect, or Ctrl-C), then — unless interrupted — bring the character to rest,
        standing, if ``settle``. Iterations go on the wall clock with ``options.realtime``,
        else on a virtual clock."""
        if not (np.isfinite(duration) and duration > 0):
            raise ConfigurationError(f"duration must be > 0 s, got {duration}")
        self._stop.clear()
        self.device.start()
        self.termination = "duration"
        period = self.period_frames / self.fps
        wall0 = time.perf_counter()
        if not self.blocks:  # the character stands while the first commit horizon passes
            while self.animator.state.frame < self.horizon_frames:
                self.blocks.append(self.animator.advance(self.timeline, self.period_frames))
        play0 = self.time - self.horizon_frames / self.fps
        k = 0
        try:
            while True:
                t = play0 + k * period
                if t >= duration - 1e-9:
                    break
                if self._stop.is_set():
                    self.termination = "stopped"
                    break
                if self.disconnected and self._standing():
                    self.termination = "disconnected"
                    break
                if self.options.realtime:
                    delay = wall0 + (t - play0) - time.perf_counter()
                    if delay > 0:
                        time.sleep(delay)
                self._iteration(t, stopping=self.disconnected)
                k += 1
            if settle:
                guard = k + int(30.0 / period)
                while not self._standing() and k < guard:
                    t = play0 + k * period
                    self._iteration(t, stopping=True)
                    k += 1
        except KeyboardInterrupt:
            self.termination = "KeyboardInterrupt"
            log.warning("interactive session interrupted by Ctrl-C: keeping what was played")
        if self.view is not None:
            self.view.finish(self)
        return InteractiveResult(
            self.termination, self.time, len(self.iterations), self.distance, list(self.events)
        )

    # -- what was played -----------------------------------------------------------------------
    @property
    def root(self) -> np.ndarray:
        """Played root poses ``(F, 3)`` (x, y, θ) at every frame."""
        return np.vstack([b.root for b in self.blocks]) if self.blocks else np.zeros((0, 3))

    @property
    def distance(self) -> float:
        """Distance walked by the root so far (m)."""
        root = self.root
        return float(np.linalg.norm(np.diff(root[:, :2], axis=0), axis=1).sum())

    def footsteps(self) -> list[Footstep]:
        """Every stance of the frames made: anchor and the times it was stood on."""
        steps: dict[tuple[int, int], list] = {}
        for b in self.blocks:
            for f in range(2):
                for i in np.flatnonzero(b.contacts[:, f]):
                    key = (f, int(b.stance_index[i, f]))
                    t = float(b.times[i])
                    if key in steps:
                        steps[key][1] = t
                    else:
                        steps[key] = [t, t, b.anchors[i, f]]
        out = [
            Footstep(f, float(a[0]), float(a[1]), float(a[2]), t0, t1)
            for (f, _), (t0, t1, a) in steps.items()
        ]
        return sorted(out, key=lambda s: (s.start, s.foot))

    def animation(self) -> Animation:
        """The whole session's animation so far (every frame played)."""
        if not self.blocks:
            raise HppIrrtError("the session has no frames yet: call run() first")
        cat = np.concatenate
        moving = np.flatnonzero(np.any(np.abs(cat([b.controls for b in self.blocks])) > 0, 1))
        times = cat([b.times for b in self.blocks])
        return Animation(
            times=times,
            configurations=np.vstack([b.configurations for b in self.blocks]),
            root=self.root,
            controls=np.vstack([b.controls for b in self.blocks]),
            phase=cat([b.phase for b in self.blocks]),
            contacts=np.vstack([b.contacts for b in self.blocks]),
            footsteps=self.footsteps(),
            fps=self.fps,
            motion_duration=float(times[moving[-1]]) if moving.size else 0.0,
            root_path=self.root,
            compute_time=float(sum(r.timings.get("animate", 0.0) for r in self.iterations)),
            human=self.human,
        )

    def latencies(self, cpu: bool = False) -> np.ndarray:
        """Wall time (s) of each iteration (its thread's CPU time with ``cpu``)."""
        return np.array([r.cpu if cpu else r.latency for r in self.iterations])

    def record(self) -> dict[str, Any]:
        """The self-describing record of the session (JSON-ready): settings, targets, the
        played root, every iteration's timings, events."""
        lat = self.latencies()
        root = self.root
        times = np.concatenate([b.times for b in self.blocks]) if self.blocks else np.zeros(0)
        targets = self.targets
        return {
            "kind": "hpp-irrt interactive locomotion session",
            "format": 1,
            "problem": {
                "name": self.problem.name,
                "source": str(self.problem.source) if self.problem.source else None,
                "start": self.q0.tolist(),
                "position_problem": {
                    "radius": float(self.position.robot.radius(horizontal=True) / np.sqrt(2)),
                    "resolution": self.position.resolution,
                    "security_margin": self.position.security_margin,
                },
            },
            "device": {"name": self.device.name, "kind": type(self.device).__name__},
            "settings": {
                "seed": self.seed,
                "options": _plain(asdict(self.options)),
                "limits": asdict(self.limits),
                "fps": self.fps,
                "period_frames": self.period_frames,
                "horizon_frames": self.horizon_frames,
            },
            "summary": {
                "termination": self.termination,
                "duration": self.time,
                "frames": int(times.size),
                "iterations": len(self.iterations),
                "distance": self.distance,
                "latency_p50": float(np.percentile(lat, 50)) if lat.size else None,
                "latency_p95": float(np.percentile(lat, 95)) if lat.size else None,
                "latency_max": float(lat.max()) if lat.size else None,
                "events": len(self.events),
            },
            "units": {"time": "s", "length": "m", "angle": "rad", "latency": "s"},
            "targets": {
                "t": [t for t, *_ in targets],
                "target": [x.tolist() for _, x, _, _ in targets],
                "goal": [None if g is None else g.tolist() for _, _, g, _ in targets],
                "status": [s for *_, s in targets],
            },
            "root": {
                "t": times.tolist(),
                "x": root[:, 0].tolist(),
                "y": root[:, 1].tolist(),
                "theta": root[:, 2].tolist(),
            },
            "iterations": [
                {
                    "t": r.t,
                    "join": r.join,
                    "action": r.action,
                    "latency": r.latency,
                    "cpu": r.cpu,
                    "nodes": r.nodes,
                    **{f"{k}_time": v for k, v in r.timings.items()},
                }
                for r in self.iterations
            ],
            "events": [asdict(e) for e in self.events],
        }

    def save_json(self, path: str | FilePath) -> FilePath:
        path = FilePath(path)
        path.write_text(json.dumps(self.record(), indent=1))
        return path

    def save_html(self, path: str | FilePath, autoplay: bool = True) -> FilePath:
        """The standalone HTML replay of the whole session (play and scrub), with the
        targets (:mod:`.live_view`)."""
        from .live_view import save_session_html

        return save_session_html(self, path, autoplay=autoplay)


def make_target_device(
    kind: str, position: Problem, seed: int = 0, dexterity: str = "medium", **options: Any
) -> Device:
    """A device moving the target in the position problem ``position``: ``"simulated"`` is
    a :class:`~hpp_irrt.devices.target_user.TargetUser` touring the scene (seeded; options:
    ``tour=`` :class:`~hpp_irrt.devices.target_user.TourOptions`, ``start=``); the other
    kinds are :func:`~hpp_irrt.devices.make_device`'s, on the position space, rate devices
    moving the target at walking pace (1.2 m/s at full deflection) from ``q0``."""
    from ..devices import make_device
    from ..devices.gamepad_device import GamepadOptions
    from ..devices.notebook_device import NotebookOptions
    from ..devices.spacemouse_device import SpaceMouseOptions
    from ..devices.target_user import TargetUser

    if kind == "simulated":
        options.pop("q0", None)
        return TargetUser.tour(position, seed, options.pop("tour", None), **options)
    speeds = (1.2, 1.2, 1.2, 1.0, 1.0, 1.0)
    defaults = {"keyboard": NotebookOptions, "gamepad": GamepadOptions}
    if kind in ("keyboard", "gamepad", "spacemouse") and "options" not in options:
        cls = defaults.get(kind, SpaceMouseOptions)
        options["options"] = cls(speeds=speeds)
    if kind not in ("keyboard", "gamepad", "spacemouse"):
        options.pop("q0", None)
    return make_device(kind, position, dexterity, seed, **options)


def _plain(value: Any) -> Any:
    """``value`` with tuples as lists and non-finite floats as strings (JSON-ready)."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, float) and not np.isfinite(value):
        return str(value)
    return value
