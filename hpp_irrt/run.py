"""A planning run: a planner by name, then the path optimizer, and the run's record.

The record (:class:`~hpp_irrt.records.Record`, ``kind == "run"``) holds the figures and
everything needed to re-check the path independently of hpp-irrt; see :mod:`hpp_irrt.records`.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from typing import Any

from .optimizers import RandomShortcut, RandomShortcutOptions
from .planners import PLANNERS, Planner, Solution
from .problem import Problem
from .records import Record, RunRecord
from .records import run_record as record
from .steering.path import Path

__all__ = ["Record", "RunRecord", "make_planner", "plan", "record"]

log = logging.getLogger(__name__)


def make_planner(name: str, problem: Problem, seed: int = 0, options: Any = None) -> Planner:
    """A planner by name (``rrt``, ``rrtconnect``, ``irrt``...)."""
    try:
        cls = PLANNERS[name]
    except KeyError:
        raise ValueError(
            f"unknown planner {name!r}; known planners: {', '.join(sorted(PLANNERS))}"
        ) from None
    return cls(problem, options, seed)


def plan(
    problem: Problem,
    planner: str | Planner = "rrtconnect",
    seed: int = 0,
    time_limit: float = 10.0,
    shortcut: RandomShortcutOptions | None = None,
    callback: Callable[[Planner], None] | None = None,
) -> tuple[Record, Solution, Path | None]:
    """Solve ``problem`` then shorten the path; returns (record, solution, optimised path).

    ``callback(planner)`` runs after each planner step (a progress line, a live view).
    """
    if not isinstance(planner, Planner):
        planner = make_planner(planner, problem, seed)
    solution = planner.solve(time_limit=time_limit, callback=callback)
    path, spent = solution.path, 0.0
    if path is not None:
        start = time.perf_counter()
        path = RandomShortcut(problem, shortcut, seed).optimize(
            path, solution.stats.collision_checks
        )
        spent = time.perf_counter() - start
    return record(problem, planner, solution, path, spent), solution, path
