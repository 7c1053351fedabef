"""Random shortcut (Geraerts & Overmars 2007): replace random sub-paths by direct edges.

Each round draws ``batch_size`` random pairs of arc lengths ``s0 < s1`` on the path, validates
the direct edges ``q(s0) → q(s1)`` in one batched call, and applies the valid one that
shortens the path most. Validation is the problem's, so the result stays collision free
(certified, like the planners' edges). Random draws use the optimizer's own seeded
generator.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..problem import Problem
from ..steering.path import Path


@dataclass
class RandomShortcutOptions:
    """Options of :class:`RandomShortcut`.

    Attributes:
        rounds: number of rounds (each applies at most one shortcut).
        batch_size: candidate shortcuts validated per round.
        time_limit: seconds; stop earlier when reached (``None``: no limit).
        min_gain: smallest length reduction (metric units) worth a shortcut.
    """

    rounds: int = 100
    batch_size: int = 16
    time_limit: float | None = None
    min_gain: float = 1e-6


class RandomShortcut:
    """Shortens paths by random shortcuts."""

    def __init__(
        self, problem: Problem, options: RandomShortcutOptions | None = None, seed: int = 0
    ) -> None:
        self.problem = problem
        self.options = options or RandomShortcutOptions()
        self.rng = np.random.default_rng(seed)

    def optimize(self, path: Path) -> Path:
        """A path no longer than ``path`` with the same end points."""
        opts = self.options
        deadline = time.perf_counter() + opts.time_limit if opts.time_limit else float("inf")
        for _ in range(opts.rounds):
            if time.perf_counter() > deadline or len(path) < 3 or path.length <= 0:
                break
            s = np.sort(self.rng.uniform(0.0, path.length, size=(opts.batch_size, 2)), axis=1)
            Q0, Q1 = path.eval_many(s[:, 0]), path.eval_many(s[:, 1])
            result = self.problem.path_validation.validate_edges(Q0, Q1)
            gain = np.where(result.valid, (s[:, 1] - s[:, 0]) - result.length, -np.inf)
            best = int(np.argmax(gain))
            if gain[best] < opts.min_gain:
                continue
            s0, s1 = s[best]
            before = path.waypoints[path.cumulative < s0]
            after = path.waypoints[path.cumulative > s1]
            path = Path(
                self.problem.space,
                np.concatenate([before, Q0[best : best + 1], Q1[best : best + 1], after]),
            )
        return path
