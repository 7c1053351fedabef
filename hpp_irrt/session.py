"""An interactive session: the device loop and the IRRT planner loop, in parallel.

The two loops run at unrelated rates and never wait for each other (paper §3.1). The
device loop (:mod:`hpp_irrt.device_loop`, its own process by default) writes the user's
state into shared memory; the planner (:class:`~hpp_irrt.planners.irrt.IRRT`, in the
calling thread) reads the freshest state at each step and writes ``Fa`` back. All three
regimes of the paper follow: a user faster than the planner (each step takes the latest
state, the tree tracks it), an idle user (activity 0: the planner explores as RRT and
``Fa`` shows the way — rendered on devices with force output and as an arrow), and any
ratio of rates.

:meth:`InteractiveSession.run` returns the tree, the solution if any, the device
statistics and a :class:`~hpp_irrt.session_record.SessionRecord` — also when stopped by
:meth:`~InteractiveSession.stop` from another thread, by Ctrl-C, or when the device
disconnects (the planner then goes on as RRT and the session reports it).
"""

from __future__ import annotations

import logging
import os
import threading
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .device_loop import DeviceLog, DeviceLoop, DeviceLoopOptions
from .devices import Device, DeviceError, check_device
from .interaction import Feedback, UserState
from .optimizers import RandomShortcut
from .planners import IRRT, IRRTOptions, Solution
from .planners.termination import AnyOf, ExternalStop, TerminationCondition, TimeLimit
from .problem import Problem
from .session_record import SessionRecord, tree_digest
from .steering.path import Path

log = logging.getLogger(__name__)


class SharedUserSource:
    """The planner's side of the shared block: a :class:`~hpp_irrt.interaction.UserSource`."""

    def __init__(self, loop: DeviceLoop) -> None:
        self.loop = loop
        self.feedback: Feedback | None = None
        self.disconnected_at_step: int | None = None
        self.stale_steps = 0

    def user_state(self, step: int) -> UserState | None:
        state = self.loop.shared.read_user()
        if state is None:
            return None
        t, q, q_before, activity, stale, connected = state
        if not connected and self.disconnected_at_step is None:
            self.disconnected_at_step = step
            log.warning("device disconnected at planner step %d: going on as plain RRT", step)
        self.stale_steps += int(stale)
        active = activity if connected and not stale else 0.0
        return UserState(t, q, q_before, active, connected and not stale)

    def publish(self, feedback: Feedback) -> None:
        self.feedback = feedback
        self.loop.shared.write_force(feedback.fa)


@dataclass
class SessionResult:
    """What a session produced."""

    solution: Solution
    path: Path | None  # the solution after shortcut optimisation
    record: SessionRecord
    device_log: DeviceLog
    planner: IRRT
    shortcut_time: float = 0.0
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def device_stats(self) -> dict[str, Any]:
        stats = self.device_log.summary()
        stats["disconnected_at_step"] = self.record.disconnected_at_step
        return stats


class InteractiveSession:
    """Runs IRRT with a device (or a simulated user) on a problem.

    Args:
        problem: the planning problem.
        device: the interaction device (its ``nq`` must match the problem's).
        options: the planner's options (defaults of :class:`IRRTOptions`).
        seed: the planner's seed.
        loop_options: the device loop's options.
        viewer: a :class:`~hpp_irrt.viewer.PlanningViewer` to update live (optional).
        viewer_period: seconds between live viewer updates.
    """

    def __init__(
        self,
        problem: Problem,
        device: Device,
        options: IRRTOptions | None = None,
        seed: int = 0,
        loop_options: DeviceLoopOptions | None = None,
        viewer: Any = None,
        viewer_period: float = 0.1,
    ) -> None:
        check_device(device, problem.space)
        self.problem, self.device = problem, device
        self.options = options or IRRTOptions()
        self.seed = seed
        self.loop_options = loop_options or DeviceLoopOptions()
        self.viewer, self.viewer_period = viewer, viewer_period
        self._stop = ExternalStop()
        self.planner: IRRT | None = None
        self.loop: DeviceLoop | None = None
        self._lock = threading.Lock()

    def stop(self) -> None:
        """End a running session after the current planner step (thread-safe)."""
        self._stop.stop()

    def run(
        self,
        time_limit: float | None = None,
        termination: TerminationCondition | None = None,
        stop_on_solution: bool = True,
        shortcut: bool = True,
    ) -> SessionResult:
        """Start the device loop, plan until solved / stopped / limits, stop, report."""
        conditions: list[TerminationCondition] = [self._stop]
        if time_limit is not None:
            conditions.append(TimeLimit(time_limit))
        if termination is not None:
            conditions.append(termination)
        if len(conditions) == 1:
            raise ValueError("a session needs a time limit or a termination condition")
        loop = DeviceLoop(self.device, self.problem.space, self.loop_options)
        source = SharedUserSource(loop)
        planner = IRRT(self.problem, self.options, self.seed, user=source)
        self.loop, self.planner = loop, planner
        checker = self.problem.checker
        threads = checker.threads
        if loop.process and os.cpu_count() and checker.threads >= os.cpu_count():
            checker.threads = max(1, os.cpu_count() - 1)  # leave a core to the device loop
        loop.start()
        try:
            if not loop.wait_started():
                if not loop.running:  # the device failed before its first sample
                    error = loop.stop().error
                    raise DeviceError(f"device {self.device.name!r} could not start: {error}")
                log.warning(
                    "no sample from device %r yet: the planner starts as plain RRT",
                    self.device.name,
                )
            solution = self._plan(planner, conditions, stop_on_solution)
        finally:
            device_log = loop.stop()
            checker.threads = threads
        if device_log.error:
            log.warning("device %r: %s", self.device.name, device_log.error)
        path, spent = solution.path, 0.0
        if path is not None and shortcut:
            start = time.perf_counter()
            path = RandomShortcut(self.problem, seed=self.seed).optimize(path, solution.stats.time)
            spent = time.perf_counter() - start
        record = SessionRecord.from_run(
            self.problem,
            planner,
            solution,
            self.options,
            self.device,
            device_log,
            source.disconnected_at_step,
        )
        if self.viewer is not None:
            self._final_view(planner, solution, path)
        return SessionResult(solution, path, record, device_log, planner, spent)

    def _plan(
        self, planner: IRRT, conditions: list[TerminationCondition], stop_on_solution: bool
    ) -> Solution:
        next_view = [0.0]

        def live_view(planner: IRRT) -> None:
            if self.viewer is not None and time.perf_counter() >= next_view[0]:
                self._live_view(planner)
                next_view[0] = time.perf_counter() + self.viewer_period

        return planner.solve(
            AnyOf(*conditions), stop_on_solution=stop_on_solution, callback=live_view
        )

    # -- viewer ----------------------------------------------------------------------------
    def _live_view(self, planner: IRRT) -> None:
        viewer = self.viewer
        viewer.update_tree(planner.trees[0])
        if planner.forces is not None:
            show_forces(viewer, self.problem, planner.forces)
            viewer.show(planner.forces.q_user)

    def _final_view(self, planner: IRRT, solution: Solution, path: Path | None) -> None:
        viewer = self.viewer
        viewer.show_tree(planner.trees[0], color_by="collisions")
        show_user_path(viewer, self.problem, planner)
        if planner.forces is not None:
            show_forces(viewer, self.problem, planner.forces)
        if path is not None:
            viewer.show_path(path)
            viewer.animate(path)


def user_path(problem: Problem, planner: IRRT) -> tuple[np.ndarray, np.ndarray]:
    """The user's configurations the planner consumed, and whether each collides."""
    if not planner.events:
        return np.zeros((0, problem.space.nq)), np.zeros(0, dtype=bool)
    Q = np.array([e.state.q for e in planner.events])
    Q = Q[np.r_[True, np.any(np.abs(np.diff(Q, axis=0)) > 1e-9, axis=1)]]
    return Q, problem.checker.collisions(Q)


def show_user_path(viewer, problem: Problem, planner: IRRT) -> None:
    Q, colliding = user_path(problem, planner)
    if len(Q) > 1:
        viewer.show_user_path(Q, colliding)


def show_forces(viewer, problem: Problem, forces, scale: float = 1.0) -> None:
    """``Fa`` (red), ``Fu`` (green), ``Fr`` (blue) as arrows at the user's root position,
    drawn by their translation part (the world-frame Δp of the tangent vectors)."""
    origin = viewer.positions(forces.q_user)[0]
    dims = 3 if problem.root_joint == "freeflyer" else 2
    for name, vector, color in (
        ("Fa", forces.fa, 0xDD2222),
        ("Fu", forces.fu, 0x22AA22),
        ("Fr", forces.fr, 0x2255DD),
    ):
        arrow = np.zeros(3)
        arrow[:dims] = scale * np.asarray(vector)[:dims]
        viewer.show_arrow(name, origin, arrow, color)


def replay(record: SessionRecord, problem: Problem | None = None) -> tuple[Solution, IRRT, bool]:
    """Re-run the planner on a recorded session's events; returns (solution, planner, same tree)."""
    from .interaction import ReplayedUser

    problem = problem or record.load_problem()
    record.check_problem(problem)
    planner = IRRT(
        problem, record.planner_options(), record.seed, user=ReplayedUser(record.events())
    )
    planner.start_solve()
    solved = False
    for _ in range(record.steps):
        solved = planner.step() or solved
    planner.stats.termination = "replayed"
    solution = planner.finish_solve()
    return solution, planner, tree_digest(planner.trees[0]) == record.tree_digest


__all__ = [
    "InteractiveSession",
    "SessionResult",
    "SharedUserSource",
    "replay",
    "show_forces",
    "user_path",
]
