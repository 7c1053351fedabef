"""The planner interface: ``start_solve`` / ``step`` / ``finish_solve``, and ``solve``.

A planner is interruptible between steps: ``solve`` checks its termination condition
after every ``step()``, and ``interrupt()`` (thread-safe) makes the running ``solve`` return
after the current step with everything built so far (trees, statistics).
"""

from __future__ import annotations

import dataclasses
import logging
import threading
import time
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any, ClassVar

import numpy as np

from ..errors import PlanningError
from ..problem import Problem
from ..steering.path import Path
from .termination import AnyOf, ExternalStop, TerminationCondition, TimeLimit
from .tree import Tree

log = logging.getLogger(__name__)


@dataclass
class PlannerStats:
    """What a run did: iterations are samples drawn; steps are calls to ``step()``."""

    iterations: int = 0
    steps: int = 0
    nodes: int = 0
    collision_checks: int = 0
    collision_seconds: float = 0.0
    time: float = 0.0
    solved: bool = False
    termination: str = ""

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass
class Solution:
    """The result of ``solve``: the path if solved, the statistics and the trees."""

    solved: bool
    path: Path | None
    stats: PlannerStats
    trees: list[Tree] = field(default_factory=list)


class Planner(ABC):
    """Base class of the planners.

    Args:
        problem: the query, configuration space, checker and path validation.
        options: the planner's options dataclass (``Options``), defaults if ``None``.
        seed: seed of the planner's own ``numpy.random.Generator``.
    """

    name: ClassVar[str] = "planner"
    Options: ClassVar[type] = object

    def __init__(self, problem: Problem, options: Any = None, seed: int = 0) -> None:
        self.problem = problem
        self.options = options if options is not None else self.Options()
        self.seed = int(seed)
        self.rng = np.random.default_rng(self.seed)
        self.stats = PlannerStats()
        self.trees: list[Tree] = []
        self._solution: np.ndarray | None = None  # waypoints
        self._stop = threading.Event()
        self._started = False
        self._t0 = 0.0
        self._checks0 = 0
        self._seconds0 = 0.0

    @property
    def extend_step(self) -> float:
        step = getattr(self.options, "extend_step", None)
        return float(step if step is not None else self.problem.extend_step)

    # -- HPP's start_solve / one_step / finish_solve ---------------------------------------
    def start_solve(self) -> None:
        """Reset the statistics and build the initial tree(s)."""
        self.rng = np.random.default_rng(self.seed)
        self.stats = PlannerStats()
        self._solution = None
        self._stop.clear()
        self._t0 = time.perf_counter()
        self._checks0 = self.problem.checker.stats.checks
        self._seconds0 = self.problem.checker.stats.seconds
        self.trees = self._initial_trees()
        self._started = True

    @abstractmethod
    def _initial_trees(self) -> list[Tree]: ...

    @abstractmethod
    def _step(self) -> np.ndarray | None:
        """One round of the algorithm; returns the solution waypoints when found."""

    def step(self) -> bool:
        """One round; returns whether the problem is solved."""
        if not self._started:
            raise PlanningError(f"{self.name}: call start_solve() before step()")
        found = self._step()
        self.stats.steps += 1
        if found is not None and self._solution is None:
            self._solution = found  # later steps keep growing the trees; the first path stays
        self._update_stats()
        return self._solution is not None

    def _update_stats(self) -> None:
        checker = self.problem.checker.stats
        self.stats.nodes = sum(len(t) for t in self.trees)
        self.stats.collision_checks = checker.checks - self._checks0
        self.stats.collision_seconds = checker.seconds - self._seconds0
        self.stats.time = time.perf_counter() - self._t0
        self.stats.solved = self._solution is not None

    def finish_solve(self) -> Solution:
        """Package the current state as a :class:`Solution` (callable at any time)."""
        self._update_stats()
        path = None if self._solution is None else Path(self.problem.space, self._solution)
        return Solution(
            self._solution is not None, path, dataclasses.replace(self.stats), list(self.trees)
        )

    def interrupt(self) -> None:
        """Make a running ``solve`` return after its current step (thread-safe)."""
        self._stop.set()

    def solve(
        self,
        termination: TerminationCondition | None = None,
        time_limit: float | None = None,
        stop_on_solution: bool = True,
        callback: Callable[[Planner], None] | None = None,
    ) -> Solution:
        """Run ``step()`` until solved, interrupted, or ``termination`` / ``time_limit``.

        ``callback(planner)`` runs after every step that does not end the solve (a live
        viewer, a progress bar); Ctrl-C ends the solve and keeps what was built.
        """
        conditions = [c for c in (termination,) if c is not None]
        if time_limit is not None:
            conditions.append(TimeLimit(time_limit))
        if not conditions:
            raise PlanningError(
                f"{self.name}: solve() needs a termination condition or a time limit"
            )
        stop = ExternalStop()
        stop.event = self._stop
        condition = AnyOf(*conditions, stop)
        self.start_solve()
        condition.start()
        reason = "solved"
        try:
            while True:
                if self.step() and stop_on_solution:
                    break
                if condition(self):
                    reason = condition.reason()
                    break
                if callback is not None:
                    callback(self)
        except KeyboardInterrupt:
            reason = "KeyboardInterrupt"
            log.warning("%s interrupted by Ctrl-C; returning the trees built so far", self.name)
        self.stats.termination = reason
        return self.finish_solve()
