"""Random shortcut (Geraerts & Overmars 2007): replace random sub-paths by direct edges.

A greedy pass comes first (``greedy``): from the start, the local paths to the later
waypoints are validated in batched calls of ``group``, the farthest first, and the farthest
valid one is kept, then again from there — it removes most of a planner's detours for a few
calls. Then each round draws
``batch_size`` random pairs of parameters ``s0 < s1`` on the path, joins
``q(s0) → q(s1)`` with the steering method (the problem's, or the one given), validates those
local paths by decreasing gain, ``group`` per batched call, until a call finds valid ones,
and applies every valid one of that call that overlaps no better one (they were checked
anyway: more gain for the same checks). The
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
from ..steering.local_path import LocalPaths
from ..steering.path import Path


@dataclass
class RandomShortcutOptions:
    """Options of :class:`RandomShortcut`.

    Attributes:
        rounds: number of rounds (each applies the disjoint valid shortcuts of one call).
        batch_size: candidate shortcuts drawn per round; they are validated by decreasing
            gain, ``group`` at a time, until one is valid.
        group: candidates validated per batched call. One call a round (``group`` =
            ``batch_size``, the default) takes less time than several small calls for the
            same checks: a validation call pays a fixed Python cost per round of its
            search, whatever its number of edges. ``python benchmarks/shortcut_budget.py
            --problems apartment,doors,silencer,crate --seeds 0:5 --shares 1,0.5 --groups
            4,8`` (RRT-Connect's paths; shortcut time ÷ planning time, medians): apartment
            0.74 against 1.06 with 4, doors 0.52 against 1.01, silencer 0.62 against 0.74,
            crate 0.27 against 0.43, at the same lengths (within 0.1 %).
        time_limit: seconds; stop earlier when reached (``None``: no limit).
        check_share: with ``optimize(path, planning_checks=N)``, stop once the shortcut has
            spent ``check_share·N`` collision checks (at least ``min_checks``): it then costs
            about that share of the planning, and — unlike a time budget — gives the same
            path for the same seed on any machine.
        min_checks: smallest budget of ``check_share``.
        min_gain: smallest length reduction (metric units) worth a shortcut.
        greedy: start with the greedy pass over the waypoints (module docstring).
    """

    rounds: int = 100
    batch_size: int = 16
    group: int = 16
    time_limit: float | None = None
    check_share: float = 1.0
    min_checks: int = 5000
    greedy: bool = True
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

    def optimize(self, path: Path | None, planning_checks: int | None = None) -> Path:
        """A path no longer than ``path`` with the same end points; ``planning_checks`` (the
        planner's collision checks) bounds the work to ``check_share`` of it (see
        :class:`RandomShortcutOptions`)."""
        if not isinstance(path, Path):
            raise PlanningError(
                f"RandomShortcut.optimize needs a Path, got {type(path).__name__} (did the "
                "planner solve? check solution.solved before optimising)"
            )
        opts = self.options
        deadline = time.perf_counter() + opts.time_limit if opts.time_limit else float("inf")
        stats = self.problem.checker.stats
        checks = float("inf")
        if planning_checks is not None:
            checks = stats.checks + max(opts.check_share * planning_checks, opts.min_checks)
        if opts.greedy:
            path = self.greedy(path)
        for _ in range(opts.rounds):
            if time.perf_counter() > deadline or stats.checks >= checks:
                break
            if len(path) < 3 or path.length <= 0:
                break
            s = np.sort(self.rng.uniform(0.0, path.length, size=(opts.batch_size, 2)), axis=1)
            Q0, Q1 = path.eval_many(s[:, 0]), path.eval_many(s[:, 1])
            links, joined = self.steering.steer(Q0, Q1)
            gain = np.where(joined, (s[:, 1] - s[:, 0]) - links.length, -np.inf)
            order = np.flatnonzero(gain >= opts.min_gain)
            order = order[np.argsort(-gain[order], kind="stable")]
            chosen: list[int] = []
            for a in range(0, order.size, opts.group):
                group = order[a : a + opts.group]
                valid = group[self.validation.validate(links.take(group), "none").valid]
                # every valid one of the group that overlaps no better one: all were checked
                for k in valid:  # by decreasing gain
                    if all(s[k, 1] <= s[j, 0] or s[k, 0] >= s[j, 1] for j in chosen):
                        chosen.append(int(k))
                if chosen:
                    break
            if chosen:
                path = self._apply(path, links, s, sorted(chosen, key=lambda k: s[k, 0]))
        return path

    def _apply(self, path: Path, links: LocalPaths, s: np.ndarray, chosen: list[int]) -> Path:
        """``path`` with the disjoint sub-paths ``[s[k, 0], s[k, 1]]`` (in order) replaced by
        the local paths ``links[k]``."""
        pieces, at = [], 0.0
        for k in chosen:
            s0, s1 = s[k]
            pieces.append(path.extract(at, s0))
            pieces.append(Path(self.problem.space, local_paths=links.take(np.array([k]))))
            at = s1
        pieces.append(path.extract(at, path.length))
        return Path.concatenate(pieces)

    def greedy(self, path: Path) -> Path:
        """From each kept waypoint, jump to the farthest later waypoint whose local path is
        valid and shorter than the path between them (batched: links tried ``group`` at a
        time, the farthest first)."""
        waypoints, cumulative = path.waypoints, path.cumulative
        i, pieces = 0, []
        while i < len(waypoints) - 1:
            later = np.arange(i + 2, len(waypoints))
            best = None
            if later.size:
                links, joined = self.steering.steer(
                    np.repeat(waypoints[i : i + 1], later.size, 0), waypoints[later]
                )
                along = cumulative[later] - cumulative[i]
                useful = np.flatnonzero(joined & (links.length < along - self.options.min_gain))
                # the farthest first, a group per call: the first group with a valid link
                # holds the farthest valid one (the nearer links are not checked)
                group = self.options.group
                for b in range(useful.size, 0, -group):
                    tried = useful[max(0, b - group) : b]
                    valid = self.validation.validate(links.take(tried), "none").valid
                    if valid.any():
                        k = int(tried[np.flatnonzero(valid)[-1]])
                        best = (int(later[k]), links.take(np.array([k])))
                        break
            if best is None:
                pieces.append(path.extract(cumulative[i], cumulative[i + 1]))
                i += 1
            else:
                pieces.append(Path(self.problem.space, local_paths=best[1]))
                i = best[0]
        return Path.concatenate(pieces) if pieces else path
