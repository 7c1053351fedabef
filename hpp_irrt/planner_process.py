"""IRRT in a process of its own, for sessions whose device lives in this process.

A notebook's widget device must live in the kernel, whose thread handles the widget's
messages; a planner in another thread of the kernel holds the GIL most of the time
(Pinocchio's collision calls hold it), and the messages wait for it
(``benchmarks/widget_latency.py`` measures key-down to device sample both ways). So the
session runs the planner in a child process (:mod:`hpp_irrt.child_process`), at a lower
scheduling priority (:data:`PLANNER_NICENESS`: the browser, the Jupyter server and the
kernel, which carry the user's input, are served first), reading the user's state from the
shared block that the device loop (a thread of the kernel) writes.

The child rebuilds the problem from its recipe (:func:`problem_recipe`: the problem file and
the problem's fingerprint; a problem built in code has none, and then the planner stays in
a thread) and refuses a rebuilt problem whose fingerprint differs. Every
``progress_period`` s it reports its statistics, the tree's new nodes and the pseudo-forces
(:class:`Progress`: the session's live view and status follow them); at the end it sends
the solution, the trees, the user states consumed and the counters, which the session puts
into an :class:`~hpp_irrt.planners.IRRT` of its own — so a result, its record and its replay
are the same whichever side planned. The session stops it through the block
(``PLANNER_STOP``).
"""

from __future__ import annotations

import contextlib
import logging
import os
import pickle
import time
import traceback
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from .child_process import Messages, exit_reason, start_child
from .device_channel import PLANNER_STOP, SharedState, SharedUserSource
from .errors import PlanningError
from .forces import Forces
from .planners import IRRT, IRRTOptions, PlannerStats, Solution, interactive_planner
from .planners.termination import AnyOf, TerminationCondition
from .problem import Problem, load_problem
from .records import fingerprint_differences, problem_fingerprint, validation_options

log = logging.getLogger(__name__)

#: How much lower than the session's the planner process's scheduling priority is.
PLANNER_NICENESS = 10


def problem_recipe(problem: Problem) -> dict[str, Any] | None:
    """How a fresh interpreter rebuilds ``problem``: its file and its fingerprint (scene
    parameters and every option that decides a tree, :func:`~hpp_irrt.records.
    problem_fingerprint`); ``None`` when it cannot (a problem built in code)."""
    if problem.source is None:
        return None
    return {"source": str(problem.source), "fingerprint": problem_fingerprint(problem)}


def rebuild_problem(recipe: dict[str, Any]) -> Problem:
    """The problem of a recipe; refused, naming what differs, if it is not the same one (a
    problem changed after loading)."""
    fingerprint = recipe["fingerprint"]
    problem = load_problem(
        recipe["source"],
        fingerprint["parameters"] or None,
        resolution=fingerprint["resolution"],
        extend_step=fingerprint["extend_step"],
        rotation_weight=fingerprint["rotation_weight"],
        security_margin=fingerprint["security_margin"],
        steering=fingerprint["steering"],
        distance=fingerprint["distance"],
        validation_options=validation_options(fingerprint),
    )
    differences = fingerprint_differences(fingerprint, problem_fingerprint(problem))
    if differences:
        raise PlanningError(
            f"the planner process rebuilt {problem.name!r} from {recipe['source']} but it "
            f"differs from the session's problem ({'; '.join(differences)}): changed after "
            "loading? pass planner_process=False"
        )
    return problem


@dataclass
class Progress:
    """What the planner process reports every ``progress_period`` s.

    Attributes:
        stats: the planner's statistics so far.
        first: index in the tree of the first of ``nodes``.
        nodes, parents: the nodes added to the tree since the last report, their parents.
        forces: the pseudo-forces of the last step (``None`` before the first user state).
        user: the last user state the planner read (``None`` before the first).
        disconnected_at_step: the step at which the device disconnected, if it did.
    """

    stats: PlannerStats
    first: int
    nodes: np.ndarray
    parents: np.ndarray
    forces: Forces | None
    user: Any
    disconnected_at_step: int | None


class _BlockStop(TerminationCondition):
    """Stops when the session sets ``PLANNER_STOP`` in the shared block."""

    def __init__(self, shared: SharedState) -> None:
        self.shared = shared

    def __call__(self, planner) -> bool:
        return bool(self.shared.get(PLANNER_STOP))

    def reason(self) -> str:
        return "stopped"  # as the session's ExternalStop says in a thread


def _child_main(header: dict[str, Any], payload: bytes, fd: int) -> None:
    """The planner process: rebuild the problem, plan, report progress and the result."""
    out = Messages(fd)
    logging.getLogger().addHandler(logging.NullHandler())  # the session logs what it reports
    shared = None
    try:
        request = pickle.loads(payload)
        os.nice(request["niceness"])
        problem = rebuild_problem(request["recipe"])
        problem.checker.threads = request["threads"]
        shared = SharedState.attach(
            request["path"], problem.space.nq, problem.space.nv, request["lock_timeout"]
        )
        source = SharedUserSource(shared)
        planner = interactive_planner(request["options"])(
            problem, request["options"], request["seed"], user=source
        )
        period, sent, next_report = request["progress_period"], [1], [0.0]

        def report(planner: IRRT) -> None:
            if time.perf_counter() < next_report[0]:
                return
            next_report[0] = time.perf_counter() + period
            tree = planner.trees[0]
            first, n = sent[0], len(tree)
            sent[0] = n
            out.send(
                (
                    "progress",
                    Progress(
                        replace(planner.stats),
                        first,
                        tree.nodes[first:n].copy(),
                        tree.parents[first:n].copy(),
                        planner.forces,
                        source.last,
                        source.disconnected_at_step,
                    ),
                )
            )

        condition = AnyOf(request["condition"], _BlockStop(shared))
        solution = planner.solve(
            condition, stop_on_solution=request["stop_on_solution"], callback=report
        )
        out.send(
            (
                "final",
                {
                    "solution": solution,
                    "events": planner.events,
                    "forces": planner.forces,
                    "outcomes": planner.outcomes,
                    "disconnected_at_step": source.disconnected_at_step,
                },
            )
        )
    except (BrokenPipeError, EOFError):  # the session is gone
        pass
    except Exception as exc:  # noqa: BLE001 - reported to the session
        with contextlib.suppress(BrokenPipeError, OSError):
            out.send(("error", f"{type(exc).__name__}: {exc}", traceback.format_exc()))
    finally:
        if shared is not None:
            shared.close()
        out.close()


class PlannerProcess:
    """Runs IRRT in a child process on ``problem``, guided through ``shared``.

    Args:
        problem: the session's problem (rebuilt in the child from :func:`problem_recipe`).
        options, seed: the planner's.
        shared: the block the device loop writes (file-backed).
        condition: when to stop (pickled to the child; the session adds its own stop).
        stop_on_solution: stop at the first solution.
        progress_period: seconds between progress reports.
        threads: collision-checking threads of the child.
    """

    def __init__(
        self,
        problem: Problem,
        options: IRRTOptions,
        seed: int,
        shared: SharedState,
        condition: TerminationCondition,
        stop_on_solution: bool,
        progress_period: float = 0.1,
        threads: int = 1,
    ) -> None:
        recipe = problem_recipe(problem)
        if recipe is None:
            raise PlanningError(
                f"{problem.name}: a problem built in code cannot be rebuilt in a planner process"
            )
        self.problem, self.options, self.seed, self.shared = problem, options, seed, shared
        self.request = {
            "recipe": recipe,
            "options": options,
            "seed": seed,
            "path": shared.path,
            "lock_timeout": shared.lock_timeout,
            "condition": condition,
            "stop_on_solution": stop_on_solution,
            "progress_period": progress_period,
            "threads": threads,
            "niceness": PLANNER_NICENESS,
        }
        self.payload = pickle.dumps(self.request)  # fails here, clearly, if it cannot go
        self.progress: Progress | None = None
        self._child: Any = None
        self._messages: Messages | None = None

    def start(self) -> None:
        self._child, self._messages = start_child(f"{__name__}:_child_main", {}, self.payload)

    def stop(self) -> None:
        """Make the planner stop after its current step."""
        for _ in range(20):  # a give-up is brief: try again
            if self.shared.set(PLANNER_STOP, 1.0):
                return

    def run(self, on_progress) -> tuple[IRRT, Solution, int | None]:
        """Wait for the planner (calling ``on_progress(progress)`` at each report); return an
        IRRT holding the child's trees, events and counters, the solution, and the step
        at which the device disconnected."""
        if self._child is None:
            self.start()
        final = None
        try:
            while final is None:
                try:
                    messages = self._messages.receive(0.05)
                except EOFError:
                    self._child.wait(5)
                    raise PlanningError(
                        f"the planner process died: {exit_reason(self._child.poll())}"
                    ) from None
                for message in messages:
                    if message[0] == "progress":
                        self.progress = message[1]
                        on_progress(message[1])
                    elif message[0] == "error":
                        log.debug("planner process:\n%s", message[2])
                        raise PlanningError(f"the planner process failed: {message[1]}")
                    else:
                        final = message[1]
        finally:
            self.close()
        planner = interactive_planner(self.options)(self.problem, self.options, self.seed)
        solution: Solution = final["solution"]
        planner.trees, planner.stats = solution.trees, replace(solution.stats)
        planner.guidance.events, planner.guidance.forces = final["events"], final["forces"]
        planner.outcomes = final["outcomes"]
        return planner, solution, final["disconnected_at_step"]

    def close(self) -> None:
        """Stop the child if it still runs (waiting up to 10 s, then killing it)."""
        if self._child is not None and self._child.poll() is None:
            self.stop()
            try:
                self._child.wait(10)
            except Exception:  # noqa: BLE001 - it hangs: end it
                self._child.kill()
                self._child.wait(5)
        if self._messages is not None:
            self._messages.close()
            self._messages = None
