"""Figures of a campaign: success rates, censored medians, ratios, narrowest clearances.

Conventions
    *Time to solution* is the planner's own time; a run that did not solve (time or
    iteration limit, crash, kill) counts **at the time limit** — medians are then censored:
    a median equal to the limit means "not solved in half the runs or more", and a ratio
    against it is a lower bound (shown ``≥``).
    *Checks per second* of a planner on a configuration is the total of its collision
    checks divided by the total of its planning time, over all its runs.
    The *narrowest clearance* of a planner is the smallest value of a swept parameter
    (e.g. ``hole_size``: smaller is narrower) at which it solves ≥ 90 % of its runs.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from .recheck import COLLIDES, COLLISION_FREE
from .results import RunResult

SUCCESS_THRESHOLD = 0.9


def censored_time(r: RunResult) -> float:
    """The run's time to solution, or its time limit if it did not solve."""
    if r.solved and r.time is not None:
        return min(float(r.time), float(r.time_limit))
    return float(r.time_limit)


def group(results: list[RunResult]) -> dict[tuple[str, str], list[RunResult]]:
    """Runs by (configuration id, planner label)."""
    out: dict[tuple[str, str], list[RunResult]] = {}
    for r in results:
        out.setdefault((r.config, r.label), []).append(r)
    return out


@dataclass
class Cell:
    """Figures of one planner on one problem configuration."""

    config: str
    label: str
    runs: int
    solved: int
    median_time: float
    time_limit: float
    checks_per_second: float | None
    collision_free: int
    collides: int
    max_depth: float
    median_length: float | None

    @property
    def success(self) -> float:
        return self.solved / self.runs if self.runs else 0.0

    @property
    def censored(self) -> bool:
        """The median is the time limit (half the runs or more unsolved)."""
        return self.median_time >= self.time_limit - 1e-9


def cells(results: list[RunResult]) -> dict[tuple[str, str], Cell]:
    out = {}
    for (config, label), runs in group(results).items():
        times = [censored_time(r) for r in runs]
        checked = [r for r in runs if r.collision_checks is not None and r.time]
        cps = (
            sum(r.collision_checks for r in checked) / sum(r.time for r in checked)
            if checked
            else None
        )
        lengths = [r.path_length for r in runs if r.solved and r.path_length is not None]
        out[(config, label)] = Cell(
            config=config,
            label=label,
            runs=len(runs),
            solved=sum(r.solved for r in runs),
            median_time=float(np.median(times)),
            time_limit=max(r.time_limit for r in runs),
            checks_per_second=cps,
            collision_free=sum(r.solved and r.recheck == COLLISION_FREE for r in runs),
            collides=sum(r.solved and r.recheck == COLLIDES for r in runs),
            max_depth=max([r.recheck_depth for r in runs if r.solved] or [0.0]),
            median_length=float(np.median(lengths)) if lengths else None,
        )
    return out


@dataclass
class Ratio:
    """``numerator / denominator`` of two medians or rates; ``bound``: ``≥`` or ``≤`` when
    a censored median makes the ratio a bound, ``""`` when exact."""

    value: float | None
    bound: str = ""

    def __str__(self) -> str:
        if self.value is None:
            return "-"
        if self.bound == "=":
            return "both unsolved"
        prefix = {"≥": "≥ ", "≤": "≤ "}.get(self.bound, "")
        return f"{prefix}{self.value:.2f}×" if self.value < 10 else f"{prefix}{self.value:.0f}×"


def speedup(fast: Cell, slow: Cell) -> Ratio:
    """How many times faster ``fast`` is than ``slow`` (``slow``'s median / ``fast``'s)."""
    if fast.median_time <= 0:
        return Ratio(None)
    value = slow.median_time / fast.median_time
    if fast.censored and slow.censored:
        return Ratio(1.0, "=")  # neither solves in half its runs: no information
    if slow.censored:
        return Ratio(value, "≥")
    if fast.censored:
        return Ratio(value, "≤")
    return Ratio(value)


def checks_ratio(table: dict[tuple[str, str], Cell], config: str, ours: str, peer: str) -> Ratio:
    a, b = table.get((config, ours)), table.get((config, peer))
    if not a or not b or not a.checks_per_second or not b.checks_per_second:
        return Ratio(None)
    return Ratio(a.checks_per_second / b.checks_per_second)


def swept_values(results: list[RunResult]) -> dict[str, dict[str, float]]:
    """Per problem name with exactly one varying parameter: {config id: value}."""
    by_problem: dict[str, dict[str, dict]] = {}
    for r in results:
        by_problem.setdefault(r.problem, {})[r.config] = json.loads(r.parameters or "{}")
    out = {}
    for problem, configs in by_problem.items():
        keys = {k for p in configs.values() for k in p}
        varying = [k for k in keys if len({json.dumps(p.get(k)) for p in configs.values()}) > 1]
        if len(varying) == 1:
            key = varying[0]
            out[problem] = {c: float(p[key]) for c, p in configs.items() if key in p}
    return out


def sweep_parameter(results: list[RunResult], problem: str) -> str | None:
    configs = {r.config: json.loads(r.parameters or "{}") for r in results if r.problem == problem}
    keys = {k for p in configs.values() for k in p}
    varying = [k for k in keys if len({json.dumps(p.get(k)) for p in configs.values()}) > 1]
    return varying[0] if len(varying) == 1 else None


def narrowest(
    table: dict[tuple[str, str], Cell], values: dict[str, float], label: str
) -> tuple[float | None, list[tuple[float, float]]]:
    """Smallest swept value where ``label`` solves ≥ 90 %, and (value, success) per value."""
    points = sorted(
        (value, table[(config, label)].success)
        for config, value in values.items()
        if (config, label) in table
    )
    ok = [v for v, s in points if s >= SUCCESS_THRESHOLD]
    return (min(ok) if ok else None), points


def labels_in_order(results: list[RunResult]) -> list[str]:
    """IRRT levels first (novice, medium, expert), then ours, OMPL, HPP."""
    users = {"novice": 0, "medium": 1, "expert": 2}
    library = {"ours": 1, "ompl": 2, "hpp": 3}

    def key(label_run):
        label, r = label_run
        first = 0 if r.planner == "irrt" else library.get(r.library, 4)
        return (first, users.get(r.user, 9), label)

    seen = {}
    for r in results:
        seen.setdefault(r.label, r)
    return [label for label, _ in sorted(seen.items(), key=key)]


def configs_in_order(results: list[RunResult]) -> list[str]:
    """Problems in order of appearance; swept values from widest to narrowest."""
    values = swept_values(results)
    order: dict[str, int] = {}
    for r in results:
        order.setdefault(r.problem, len(order))
    configs = {r.config: r.problem for r in results}
    return sorted(
        configs,
        key=lambda c: (order[configs[c]], -values.get(configs[c], {}).get(c, 0.0), c),
    )
