"""An interactive session: the device loop and the IRRT planner loop, in parallel.

The two loops run at unrelated rates and never wait for each other (paper §3.1). The
device loop (:mod:`hpp_irrt.device_loop`, its own process by default) writes the user's
state into shared memory (:mod:`hpp_irrt.device_channel`); the planner
(:class:`~hpp_irrt.planners.irrt.IRRT`) reads the freshest state at each step and writes
``Fa`` back. The planner runs in a background thread of this process — or, when the device
must live in this process (a notebook's widget, whose messages a planner thread would hold
up behind the GIL), in a process of its own (:mod:`hpp_irrt.planner_process`; the live view
and the status follow its reports, the result is the same).

All three regimes of the paper follow: a user faster than the planner (each step
takes the latest state, the tree tracks it), an idle user (activity 0: the planner explores
as RRT and ``Fa`` shows the way — rendered on devices with force output and as an arrow),
and any ratio of rates.

Non-blocking use (a notebook)
    :meth:`InteractiveSession.start` returns at once: the kernel stays free, so a widget
    device's events reach it with JupyterLab's default settings (a cell that blocks holds
    them back until it ends). :attr:`~InteractiveSession.running`,
    :meth:`~InteractiveSession.status` and the panel the session displays (status line and
    a stop button, ipywidgets) follow it live; :meth:`~InteractiveSession.stop` (from another
    cell, the button or a thread) ends it after the current planner step;
    :meth:`~InteractiveSession.wait` blocks until it ends and returns the result.

Blocking use (the command line, scripts)
    :meth:`~InteractiveSession.run` is ``start`` then ``wait``. The planner never runs in the
    main thread, so Ctrl-C (which Python delivers there) cannot cut a planner step in half:
    it stops the session after the current step, and the result — tree, record, device log —
    is complete and replays exactly.

Whatever ends the session — solved, a limit, ``stop()``, Ctrl-C, the device disconnecting,
the device loop's process dying — :meth:`~InteractiveSession.wait` returns a
:class:`SessionResult`; when the device is lost, the session logs it within a second and the
planner goes on as plain RRT (SPEC §3).
"""

from __future__ import annotations

import html
import logging
import os
import pickle
import threading
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .device_channel import SharedUserSource
from .device_loop import DeviceLog, DeviceLoop, DeviceLoopOptions
from .devices import Device, DeviceError, check_device_for
from .errors import HppIrrtError
from .forces import Forces
from .interaction import UserState
from .optimizers import RandomShortcut
from .planner_process import PlannerProcess, Progress, problem_recipe
from .planners import IRRT, IRRTOptions, Solution
from .planners.termination import AnyOf, ExternalStop, TerminationCondition, TimeLimit
from .planners.tree import Tree
from .problem import Problem
from .session_record import SessionRecord, tree_digest
from .steering.path import Path

log = logging.getLogger(__name__)


class SessionError(HppIrrtError):
    """A session used out of order (a result asked while it runs, started twice)."""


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


@dataclass
class SessionStatus:
    """A running session at a glance (see :meth:`InteractiveSession.status`).

    Attributes:
        state: ``"not started"``, ``"starting"``, ``"planner starting"`` (a planner process
            loading the problem), ``"running"``, or how it ended (the
            planner's termination: ``"solved"``, ``"stopped"``, ``"TimeLimit"``...; or
            ``"failed"``).
        elapsed: seconds since the planner started.
        steps, nodes: planner steps so far, nodes of the tree.
        solved: whether a solution was found.
        activity: the user's activity in the last state the planner read (0: idle / RRT).
        device: ``"ok"``, ``"stale"``, ``"disconnected"`` or why the device loop was lost.
    """

    state: str
    elapsed: float = 0.0
    steps: int = 0
    nodes: int = 0
    solved: bool = False
    activity: float = 0.0
    device: str = "ok"

    def line(self) -> str:
        return (
            f"{self.state}  {self.elapsed:.1f} s  steps {self.steps}  nodes {self.nodes}  "
            f"solved {self.solved}  user activity {self.activity:.2f}  device {self.device}"
        )


class InteractiveSession:
    """Runs IRRT with a device (or a simulated user) on a problem.

    Args:
        problem: the planning problem.
        device: the interaction device (its ``nq`` must match the problem's; one made by
            :func:`~hpp_irrt.devices.make_device` for another problem is refused).
        options: the planner's options (defaults of :class:`IRRTOptions`).
        seed: the planner's seed.
        loop_options: the device loop's options.
        viewer: a :class:`~hpp_irrt.viewer.PlanningViewer` to update live (optional).
        viewer_period: seconds between live viewer updates (each sends the new edges, the
            user's pose and three arrows, which the browser must render: more often costs
            the widget's input latency in the same browser).
        planner_process: run the planner in a process of its own
            (:mod:`hpp_irrt.planner_process`) rather than a thread. Default: when the device
            lives in this process (a notebook's widget, whose input a planner thread would
            delay) and the problem can be rebuilt from its file.
    """

    def __init__(
        self,
        problem: Problem,
        device: Device,
        options: IRRTOptions | None = None,
        seed: int = 0,
        loop_options: DeviceLoopOptions | None = None,
        viewer: Any = None,
        viewer_period: float = 0.25,
        planner_process: bool | None = None,
    ) -> None:
        check_device_for(device, problem)
        self.problem, self.device = problem, device
        self.options = options or IRRTOptions()
        self.seed = seed
        self.loop_options = loop_options or DeviceLoopOptions()
        self.viewer, self.viewer_period = viewer, viewer_period
        self.planner_process = planner_process
        self.planner: IRRT | None = None
        self.loop: DeviceLoop | None = None
        self.source: SharedUserSource | None = None
        self._runner: PlannerProcess | None = None
        self._stop = ExternalStop()
        self._thread: threading.Thread | None = None
        self._done = threading.Event()
        self._done.set()  # nothing runs yet
        self._result: SessionResult | None = None
        self._error: BaseException | None = None
        self._state = "not started"

    # -- control ---------------------------------------------------------------------------
    def start(
        self,
        time_limit: float | None = None,
        termination: TerminationCondition | None = None,
        stop_on_solution: bool = True,
        shortcut: bool = True,
    ) -> InteractiveSession:
        """Start the device loop, then the planner in the background; return at once (once
        the device has given its first sample, or failed to: a clear error)."""
        if not self._done.is_set():
            raise SessionError("this session is already running: stop() or wait() first")
        self._stop = ExternalStop()
        limits: list[TerminationCondition] = []
        if time_limit is not None:
            limits.append(TimeLimit(time_limit))
        if termination is not None:
            limits.append(termination)
        if not limits:
            raise ValueError("a session needs a time limit or a termination condition")
        self._result, self._error, self._state = None, None, "starting"
        in_process = self._planner_in_process(AnyOf(*limits))
        loop = DeviceLoop(
            self.device, self.problem.space, self.loop_options, shared_with_processes=in_process
        )
        self.loop, self.source = loop, SharedUserSource(loop.shared)
        self.planner, self._runner = None, None
        if in_process:
            self._runner = PlannerProcess(
                self.problem,
                self.options,
                self.seed,
                loop.shared,
                AnyOf(*limits),
                stop_on_solution,
                self.viewer_period,
                threads=max(1, (os.cpu_count() or 1) - 1),
            )
        else:
            self.planner = IRRT(self.problem, self.options, self.seed, user=self.source)
        checker = self.problem.checker
        threads = checker.threads
        if loop.process and os.cpu_count() and checker.threads >= os.cpu_count():
            checker.threads = max(1, os.cpu_count() - 1)  # leave a core to the device loop
        try:
            loop.start()
            if not loop.wait_started():
                if not loop.running:  # the device failed before its first sample
                    error = loop.stop().error
                    raise DeviceError(f"device {self.device.name!r} could not start: {error}")
                log.warning(
                    "no sample from device %r yet: the planner starts as plain RRT",
                    self.device.name,
                )
            if self._runner is not None:
                self._runner.start()
        except BaseException:
            if self._runner is not None:
                self._runner.close()
            if loop.running:
                loop.stop()
            checker.threads = threads
            self._state = "failed"
            raise
        self._done.clear()
        self._thread = threading.Thread(
            target=self._background,
            args=(AnyOf(self._stop, *limits), stop_on_solution, shortcut, threads),
            daemon=True,
            name="hpp-irrt-planner",
        )
        self._state = "running"
        self._thread.start()
        return self

    def _planner_in_process(self, limits: AnyOf) -> bool:
        """Whether the planner runs in a process of its own (see ``planner_process``)."""
        wanted = self.planner_process
        if wanted is False or (wanted is None and not self.device.in_process):
            return False
        if problem_recipe(self.problem) is None:
            why = "the problem was built in code, a planner process cannot rebuild it"
        else:
            try:
                pickle.dumps(limits)
                return True
            except Exception as exc:  # noqa: BLE001 - any pickling failure, explained
                why = f"the termination condition cannot be sent to it ({exc})"
        if wanted:
            raise SessionError(f"the planner cannot run in a process of its own: {why}")
        log.warning(
            "device %r lives in this process, and the planner runs in a thread of it, which "
            "delays the device's input (%s)",
            self.device.name,
            why,
        )
        return False

    def stop(self) -> None:
        """End a running session after the current planner step (thread-safe)."""
        self._stop.stop()
        runner = self._runner
        if runner is not None:
            runner.stop()

    def wait(self, timeout: float | None = None) -> SessionResult:
        """Block until the session ends and return its result; Ctrl-C stops it (the result
        is still returned; a second Ctrl-C gives up waiting)."""
        deadline = None if timeout is None else time.monotonic() + timeout
        try:
            while not self._done.wait(0.05):
                if deadline is not None and time.monotonic() > deadline:
                    raise TimeoutError(f"the session still runs after {timeout} s")
        except KeyboardInterrupt:
            log.warning("Ctrl-C: stopping the session after the current planner step")
            self.stop()
            self._done.wait()
        return self.result()

    def result(self) -> SessionResult:
        """The result of the session that ended (raises what made it fail, if anything)."""
        if not self._done.is_set():
            raise SessionError("the session is still running: wait() for it or stop() it")
        if self._error is not None:
            raise self._error
        if self._result is None:
            raise SessionError("this session has not been started")
        return self._result

    def run(
        self,
        time_limit: float | None = None,
        termination: TerminationCondition | None = None,
        stop_on_solution: bool = True,
        shortcut: bool = True,
    ) -> SessionResult:
        """Start, plan until solved / stopped / limits / Ctrl-C, stop, report (blocking)."""
        return self.start(time_limit, termination, stop_on_solution, shortcut).wait()

    @property
    def running(self) -> bool:
        """Whether the planner is running (started and not ended)."""
        return not self._done.is_set()

    def user_state(self) -> UserState | None:
        """The last user state the planner read (``None`` before the first), from any
        thread while the session runs (a planner process reports it every
        ``viewer_period`` s)."""
        runner = self._runner
        if runner is not None and self.planner is None:
            return None if runner.progress is None else runner.progress.user
        return None if self.source is None else self.source.last

    def status(self) -> SessionStatus:
        """Where the session is (readable from any thread while it runs)."""
        loop, runner = self.loop, self._runner
        progress = None if runner is None else runner.progress
        if runner is not None and progress is None and self.planner is None:
            return SessionStatus("planner starting" if self.running else self._state)
        if progress is not None and self.planner is None:
            stats, last = progress.stats, progress.user
            disconnected = progress.disconnected_at_step
        elif self.planner is not None and self.source is not None:
            stats, last = self.planner.stats, self.source.last
            disconnected = self.source.disconnected_at_step
        else:
            return SessionStatus(self._state)
        if loop is not None and loop.lost is not None:
            device = f"lost: {loop.lost}"
        elif disconnected is not None:
            device = "disconnected"
        elif last is not None and not last.connected:
            device = "stale"
        else:
            device = "ok"
        return SessionStatus(
            self._state,
            stats.time,
            stats.steps,
            stats.nodes,
            stats.solved,
            0.0 if last is None else last.activity,
            device,
        )

    # -- the background thread -------------------------------------------------------------
    def _background(
        self, condition: AnyOf, stop_on_solution: bool, shortcut: bool, threads: int
    ) -> None:
        loop = self.loop
        try:
            try:
                if self._runner is not None:
                    planner, solution, disconnected_at = self._plan_in_process(self._runner)
                    self.planner = planner
                else:
                    planner = self.planner
                    solution = self._plan(planner, condition, stop_on_solution)
                    disconnected_at = self.source.disconnected_at_step
            finally:
                device_log = loop.stop()
                self.problem.checker.threads = threads
            if device_log.error and loop.lost is None:  # (a lost loop was logged already)
                log.warning("device %r: %s", self.device.name, device_log.error)
            path, spent = solution.path, 0.0
            if path is not None and shortcut:
                start = time.perf_counter()
                path = RandomShortcut(self.problem, seed=self.seed).optimize(
                    path, solution.stats.collision_checks
                )
                spent = time.perf_counter() - start
            record = SessionRecord.from_run(
                self.problem,
                planner,
                solution,
                self.options,
                self.device,
                device_log,
                disconnected_at,
            )
            if self.viewer is not None:
                self._final_view(planner, solution, path)
            self._result = SessionResult(solution, path, record, device_log, planner, spent)
            self._state = solution.stats.termination
        except BaseException as exc:  # noqa: BLE001 - re-raised by wait() / result()
            log.debug("session failed", exc_info=True)
            self._error, self._state = exc, "failed"
        finally:
            self._done.set()

    def _plan(self, planner: IRRT, condition: AnyOf, stop_on_solution: bool) -> Solution:
        next_view = [0.0]

        def after_step(planner: IRRT) -> None:
            if self.viewer is not None and time.perf_counter() >= next_view[0]:
                self._live_view(planner.trees[0], planner.forces)
                next_view[0] = time.perf_counter() + self.viewer_period
            time.sleep(0)  # let this process's other threads (a kernel's widgets) take the GIL

        return planner.solve(condition, stop_on_solution=stop_on_solution, callback=after_step)

    def _plan_in_process(self, runner: PlannerProcess) -> tuple[IRRT, Solution, int | None]:
        """Wait for the planner process, mirroring its tree for the live view."""
        mirror = Tree(self.problem.space, self.problem.q_start)
        warned = [False]

        def on_progress(progress: Progress) -> None:
            mirror.add_many(progress.nodes, progress.parents)
            if progress.disconnected_at_step is not None and not warned[0]:
                warned[0] = True
                log.warning(
                    "device disconnected at planner step %d: going on as plain RRT",
                    progress.disconnected_at_step,
                )
            if self.viewer is not None:
                self._live_view(mirror, progress.forces)

        return runner.run(on_progress)

    # -- notebook panel ----------------------------------------------------------------------
    def panel(self, period: float = 0.25) -> Any:
        """An ipywidgets panel: the live status line and a stop button (updated every
        ``period`` s by a thread while the session runs)."""
        from .devices.errors import import_optional

        widgets = import_optional(
            "ipywidgets", "the session panel", 'pip install "hpp-irrt[notebooks]"'
        )
        label = widgets.HTML(self._status_html())
        button = widgets.Button(description="Stop", button_style="danger", icon="stop")
        button.on_click(lambda _: self.stop())
        box = widgets.VBox([label, button])

        def refresh() -> None:
            while True:
                running = self.running
                label.value = self._status_html()
                if not running:
                    button.disabled = True
                    return
                time.sleep(period)

        threading.Thread(target=refresh, daemon=True, name="hpp-irrt-panel").start()
        return box

    def _status_html(self) -> str:
        return f"<code>{html.escape(self.status().line())}</code>"

    def _repr_mimebundle_(self, **kwargs: Any) -> Any:
        try:
            return self.panel()._repr_mimebundle_(**kwargs)
        except (DeviceError, AttributeError):  # no ipywidgets: the status line as text
            return {"text/plain": self.status().line()}

    # -- viewer ----------------------------------------------------------------------------
    def _live_view(self, tree: Tree, forces: Forces | None) -> None:
        viewer = self.viewer
        viewer.update_tree(tree)
        if forces is not None:
            show_forces(viewer, self.problem, forces)
            viewer.show(forces.q_user)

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
    "SessionError",
    "SessionResult",
    "SessionStatus",
    "SharedUserSource",
    "replay",
    "show_forces",
    "user_path",
]
