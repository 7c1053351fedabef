"""The planner interface: ``start_solve`` / ``step`` / ``finish_solve``, and ``solve``.

A planner works on a :class:`~hpp_irrt.problem.Problem` (robot space, collision checking)
and a :class:`~hpp_irrt.problem.Query` (start, goal or none), with three pluggable parts
that default to the problem's: the steering method (local paths), the distance (nearest
neighbours, labels) and the path validation (longest valid prefix of a local path).

A planner is interruptible between steps: ``solve`` checks its termination condition
after every ``step()``, and ``interrupt()`` (thread-safe) makes the running ``solve`` return
after the current step with everything built so far (trees, statistics). The first step of
a planner with a goal tries the direct local path from start to goal, as HPP and OMPL do: a
query whose direct path is free is solved at once.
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
from ..problem import Problem, Query
from ..rng import check_seed
from ..spaces.configuration_space import MAX_BATCH
from ..spaces.distances import Distance
from ..steering.base import SteeringMethod
from ..steering.local_path import LocalPaths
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
        problem: configuration space, collision checking and the default parts.
        options: the planner's options dataclass (``Options``), defaults if ``None``.
        seed: seed of the planner's own ``numpy.random.Generator`` (integer >= 0).
        query: start and goal (default: the problem's own query).
        steering, distance, validation: parts replacing the problem's.
    """

    name: ClassVar[str] = "planner"
    Options: ClassVar[type] = object
    #: whether the planner needs a goal (RRT-like planners do; goal-less IRRT does not)
    needs_goal: ClassVar[bool] = True

    def __init__(
        self,
        problem: Problem,
        options: Any = None,
        seed: int = 0,
        *,
        query: Query | None = None,
        steering: SteeringMethod | None = None,
        distance: Distance | None = None,
        validation: Any = None,
    ) -> None:
        self.problem = problem
        self.options = options if options is not None else self.Options()
        self.seed = check_seed(seed, self.name)
        self.query = query if query is not None else problem.query
        if self.needs_goal and self.query.goal is None:
            raise PlanningError(
                f"{self.name} needs a goal: problem {problem.name!r} has none (add a [goal] "
                "table to its file, or pass query=problem.make_query(start, goal))"
            )
        self.steering = steering if steering is not None else problem.steering
        self.distance = distance if distance is not None else problem.distance
        self.validation = validation if validation is not None else problem.path_validation
        self.rng = np.random.default_rng(self.seed)
        self.stats = PlannerStats()
        self.trees: list[Tree] = []
        self._warm_up()
        self._solution: Path | None = None
        self._stop = threading.Event()
        self._started = False
        self._t0 = 0.0
        self._checks0 = 0
        self._seconds0 = 0.0

    def _warm_up(self) -> None:
        """Build the space's batched Lie-group models now (once per space, ~35 ms), not in
        the first solve: a solve's time is the planner's, as OMPL's ``setup()`` is not
        counted in its ``solve()``."""
        space = self.problem.space
        q = self.query.start[None, :]
        size = 64
        while size <= MAX_BATCH:
            space.integrates(np.repeat(q, size, 0), np.zeros((size, space.nv)))
            size *= 2

    @property
    def extend_step(self) -> float:
        step = getattr(self.options, "extend_step", None)
        return float(step if step is not None else self.problem.extend_step)

    # -- trees and paths -------------------------------------------------------------------
    def new_tree(self, root: np.ndarray, from_goal: bool = False) -> Tree:
        """A tree for this planner's parts; one grown from the goal ranks its nodes by
        ``d(q → node)`` (the way the solution runs) and steers reversed local paths."""
        distance = self.distance.reversed() if from_goal else self.distance
        approximation = getattr(self.options, "nearest_approximation", 0.0)
        scan = getattr(self.options, "nearest_scan", "embedded")
        return Tree(
            self.problem.space,
            root,
            distance,
            self.steering.n_params,
            approximation=approximation,
            scan=scan,
        )

    def tree_path(self, tree: Tree, i: int, steering: SteeringMethod | None = None) -> Path:
        """The path from the root of ``tree`` to node ``i``, along the stored edges."""
        chain = tree.path_to_root(i)
        nodes = tree.nodes[chain]
        if len(chain) == 1:
            return Path(self.problem.space, nodes)
        steering = steering or self.steering
        paths = steering.paths(nodes[:-1], nodes[1:], tree.params[chain[1:]])
        return Path(self.problem.space, local_paths=paths)

    def join(self, start_tree: Tree, i: int, link: LocalPaths, goal_tree: Tree, j: int) -> Path:
        """Start-tree path to node ``i``, the local path ``link`` (forward, ``i → j``), then
        the goal-tree path from node ``j`` back to the goal."""
        head = self.tree_path(start_tree, i)
        tail = self.tree_path(goal_tree, j, self.steering.reversed()).reversed()
        return Path.concatenate([head, Path(self.problem.space, local_paths=link), tail])

    def direct_path(self) -> Path | None:
        """The direct local path from start to goal if it is valid."""
        if self.query.goal is None:
            return None
        link = self.steering.steer_one(self.query.start, self.query.goal)
        if link is None or not self.validation.validate(link, "none").valid[0]:
            return None
        return Path(self.problem.space, local_paths=link)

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
    def _step(self) -> Path | None:
        """One round of the algorithm; returns the solution path when found."""

    def step(self) -> bool:
        """One round; returns whether the problem is solved."""
        if not self._started:
            raise PlanningError(f"{self.name}: call start_solve() before step()")
        if self.stats.steps == 0 and getattr(self.options, "try_direct", False):
            found = self.direct_path()
            if found is None:
                found = self._step()
        else:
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
        return Solution(
            self._solution is not None,
            self._solution,
            dataclasses.replace(self.stats),
            list(self.trees),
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
