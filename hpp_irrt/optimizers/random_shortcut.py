"""Random shortcut (Geraerts & Overmars 2007): replace random sub-paths by direct edges.

Each round draws ``batch_size`` random pairs of parameters ``s0 < s1`` on the path, joins
``q(s0) → q(s1)`` with the steering method (the problem's, or the one given), validates those
local paths in one batched call, and applies the valid one that shortens the path most. The
pieces kept are extracted from the path's own local paths, so a shortcut of a Bézier path
stays a Bézier path; validation is the problem's, so the result stays collision free.
Random draws use the optimizer's own seeded generator.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..errors import PlanningError
from ..problem import Problem
from ..rng import make_rng
from ..steering.base import SteeringMethod
from ..steering.path import Path


@dataclass
class RandomShortcutOptions:
    """Options of :class:`RandomShortcut`.

    Attributes:
        rounds: number of rounds (each applies at most one shortcut).
        batch_size: candidate shortcuts drawn per round; they are validated by decreasing
            gain, ``group`` at a time, until one is valid.
        group: candidates validated per batched call.
        time_limit: seconds; stop earlier when reached (``None``: no limit).
        time_share: with ``optimize(path, planning_time=T)``, a budget of ``time_share·T``
            seconds (at least ``min_time``) when ``time_limit`` is ``None`` — the
            shortcut then costs at most that share of the planning.
        min_time: smallest budget of ``time_share`` (s).
        min_gain: smallest length reduction (metric units) worth a shortcut.
    """

    rounds: int = 100
    batch_size: int = 16
    group: int = 4
    time_limit: float | None = None
    time_share: float = 0.5
    min_time: float = 0.01
    min_gain: float = 1e-6


class RandomShortcut:
    """Shortens paths by random shortcuts."""

    def __init__(
        self,
        problem: Problem,
        options: RandomShortcutOptions | None = None,
        seed: int = 0,
        *,
        steering: SteeringMethod | None = None,
        validation=None,
    ) -> None:
        self.problem = problem
        self.options = options or RandomShortcutOptions()
        self.rng = make_rng(seed, "RandomShortcut")
        self.steering = steering if steering is not None else problem.steering
        self.validation = validation if validation is not None else problem.path_validation

    def optimize(self, path: Path | None, planning_time: float | None = None) -> Path:
        """A path no longer than ``path`` with the same end points; ``planning_time`` (s)
        bounds the work to ``time_share`` of it (see :class:`RandomShortcutOptions`)."""
        if not isinstance(path, Path):
            raise PlanningError(
                f"RandomShortcut.optimize needs a Path, got {type(path).__name__} (did the "
                "planner solve? check solution.solved before optimising)"
            )
        opts = self.options
        budget = opts.time_limit
        if budget is None and planning_time is not None:
            budget = max(opts.time_share * planning_time, opts.min_time)
        deadline = time.perf_counter() + budget if budget is not None else float("inf")
        for _ in range(opts.rounds):
            if time.perf_counter() > deadline or len(path) < 3 or path.length <= 0:
                break
            s = np.sort(self.rng.uniform(0.0, path.length, size=(opts.batch_size, 2)), axis=1)
            Q0, Q1 = path.eval_many(s[:, 0]), path.eval_many(s[:, 1])
            links, joined = self.steering.steer(Q0, Q1)
            gain = np.where(joined, (s[:, 1] - s[:, 0]) - links.length, -np.inf)
            order = np.flatnonzero(gain >= opts.min_gain)
            order = order[np.argsort(-gain[order], kind="stable")]
            best = None
            for a in range(0, order.size, opts.group):
                group = order[a : a + opts.group]
                valid = self.validation.validate(links.take(group)).valid
                if valid.any():
                    best = int(group[np.argmax(valid)])  # the best gain of the group's valid
                    break
            if best is None:
                continue
            s0, s1 = s[best]
            link = Path(self.problem.space, local_paths=links.take(np.array([best])))
            path = Path.concatenate([path.extract(0.0, s0), link, path.extract(s1, path.length)])
        return path
