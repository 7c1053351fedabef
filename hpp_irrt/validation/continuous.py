"""Continuous (certified) validation of local paths without a margin: batched boolean checks
on a ladder of security margins.

Certificate
    A local path whose robot points move at most ``v`` per unit of parameter
    (:meth:`~hpp_irrt.steering.LocalPaths.speed_bound`) and whose sample at ``s`` is collision
    free with security margin ``M + m`` (``M`` the checker's own margin, 0 unless the user
    asks for one) keeps every robot point at least ``M`` away from the obstacles on the whole
    *cell* ``[s − m/v, s + m/v]``. The free space is not shrunk: node validity and the
    accepted edges are margin-free (or ``M``-free); only the checks that certify intervals
    use the larger margins.

Cells and margins
    Each path is cut into ``n = ceil(L·v / (resolution·κ))`` base cells (the samples of
    :class:`~hpp_irrt.validation.DiscretizedPathValidation`, ``κ`` the space's point speed
    of straight paths): a base cell is ``resolution`` long on a straight path and is certified
    by its centre checked with the *base margin* ``m₀ = ½·resolution·κ``
    (:func:`~hpp_irrt.validation.certified_margin`). A cell of level ``k`` spans ``2^k`` base
    cells and is certified by its centre checked with margin ``M + 2^k·m₀``; levels run from
    ``−levels_below`` (the *tolerance* ``m₀/2^levels_below``) to ``levels_above``. One
    :class:`pinocchio.GeometryPool` per margin level (``CollisionChecker.pool_for``), built on
    first use, so every check stays a batched ``computeCollisionsInParallel`` call.

Search (every edge of the batch at once, one round after another)
    1. *Probe*: the end of the first base cell, checked with margin ``M`` + tolerance. A path
       blocked at its very start — most extensions of a planner's tree — stops there after
       one check.
    2. *Gallop*: from the certified prefix ``[0, c]``, a round checks consecutive cells of the
       edge's level and, last, a *scout* cell one level up. All pass: the level goes up;
       only the scout fails: the level stays; either way twice as many cells next round (up
       to ``chunk``) — a free edge is crossed in a few rounds, a long stretch along an
       obstacle at its level with many cells per round.
    3. *Bisect*: at the first failing cell (not the scout) ``c`` advances to its start, the
       level goes down by one (cells half as long), half as many cells, and the failing
       centre is probed with the tolerance margin in the next round. A probe that hits
       bounds the prefix: once the certified prefix is within one base cell of it, the edge
       stops — within ``resolution`` of where a dense scan meets the obstacle.
    4. *Grazing*: a failing cell of the bottom level stops the edge (conservative: a clearance
       below the tolerance counts as a contact; a colliding edge is never accepted).
    5. *Node*: a stopped edge ends up to ``node_clearance/2`` base cell before its certified
       end, where the certified clearance is at least ``node_clearance·m₀`` (or the margin of
       its last cell): planners add nodes there and extend from them along the obstacle.

    The result is collision free (clearance ≥ ``M``) on all of ``[0, t]``, and ``t`` is at
    most one base cell short of the first point closer than the tolerance to an obstacle.

    ``"found"`` (:data:`~.base.Prefix`) stops an edge at its first probe that hits (``t``
    the certified prefix then, no bisection down to the contact).
    Each edge's result depends on that edge only (not on the batch), so replays rebuild
    the same trees.

Verdicts (``prefix="none"``: goal links, joins, shortcuts, OMPL-style extensions)
    Only whether each path is valid, so no progress from its start is needed: a
    *dichotomy* over the whole path at once, as HPP's ``Dichotomy`` does with distances.
    1. The end of each path, checked with the tolerance margin: an invalid extension of a
       planner's tree mostly stops there after one check, as in OMPL's motion validators.
    2. The path is covered by cells growing from its start (which is often a node against an
       obstacle): ``2^verdict_level`` base cells twice, then twice as long each up to
       ``2^levels_above``. A round checks the next ``verdict_cells`` cells of the cover of
       every path, twice as many the round after (up to ``chunk``): an extension's few cells
       at once, a long link through a wall (shortcuts, joins) not far past the wall.
    3. A failing cell splits in two halves, checked the next round; its centre is probed with
       the tolerance margin too if it is of level ``verdict_probe_level`` or more (a path
       through an obstacle stops there, not after a descent of the ladder). A probe that hits
       or a failing cell of the bottom level makes the path invalid; a path is valid once
       all its cells passed.
    At most ``levels_above + levels_below + 2`` rounds, each a few array operations: RRT,
    6 seeds, one run at a time, median time (checks), the gallop's verdicts → dichotomy:
    apartment 0.138 s (5.5 k) → 0.089 s (3.8 k), doors 0.43 s (16.1 k) → 0.35 s (12.6 k),
    crate 1.49 s (43.8 k) → 1.20 s (42.4 k), hole 0.30 1.94 s (80 k) → 1.48 s (57 k), the same
    trees. The cells differ from the gallop's, so an edge grazing an obstacle closer than the
    tolerance can get the other verdict (both are certified); ``verdicts="gallop"`` runs the
    prefix search and reads its verdict (replays of trees grown before the dichotomy).

Cost
    One check for an edge blocked at its start; a few for a free edge (its cells grow to
    ``2^levels_above`` base cells); near contact, cells shrink with the clearance ``d``
    (about ``m₀/d`` checks per base cell): the price of certifying a passage narrower than
    the old margin. ``benchmarks/validation_cost.py`` measures it against the discretised
    validation on a planner's edges.

Tolerance
    ``m₀/32`` (0.22 mm at 1 cm resolution on a rigid free flyer). Measured on the silencer
    (RRT, 12 000 iterations, 12 seeds): 6 solved with ``m₀/32``, 3 with ``m₀/8``, against 5
    for the uncertified discretised validation and 0 for the old certified margin: the tree
    of a tight problem lives within a few millimetres of the obstacles.

Why boolean checks, not HPP's distance bounds
    HPP's Progressive / Dichotomy step by per-pair distance lower bounds divided by the
    speed bound, and keep a validity interval per body pair. Pinocchio's batched call returns
    booleans only: distances come one configuration per call (``pin.computeDistances``,
    12–18× the cost of a batched boolean check on hole, silencer and apartment:
    ``benchmarks/validation_cost.py``), Coal's collision-time lower bound is loose (median
    1.8 % of the true distance on the silencer), and per-pair intervals would be kept in a
    Python loop over pairs. A boolean check at margin ``m`` certifies as much as an exact
    distance ``d`` when ``m`` is the ladder's level just below ``d`` — at least half of it —
    for a tenth of the cost, and stays batched.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from ..steering.local_path import LocalPaths
from .base import PREFIXES, EdgeResults, PathValidation, Prefix
from .collision import CollisionChecker
from .discretized import certified_margin


@dataclass(frozen=True)
class ContinuousOptions:
    """Options of :class:`ContinuousPathValidation` (see the module docstring).

    Attributes:
        levels_above: top level: cells of up to ``2^levels_above`` base cells, checked with
            margin ``2^levels_above·m₀`` (16 cells, ~11 cm at 1 cm resolution on a free flyer).
        levels_below: bottom level: the tolerance is ``m₀ / 2^levels_below`` (a clearance
            below it counts as a contact; 0.22 mm at 1 cm resolution on a free flyer).
        start_level: level of the first cells after the probe.
        cells_per_round: cells of an edge's first round (the scout included), and fewest
            after failures (>= 2).
        chunk: most cells per edge per round.
        node_clearance: certified clearance (× ``m₀``) sought at the end of a stopped edge,
            by backing off at most ``node_clearance/2`` base cell (0: no back-off).
        probe_first: check the end of the first base cell with the tolerance margin first
            (one check for an edge blocked at its start).
        probe_above: probe the centre of failing cells longer than a base cell too (else
            only of the shorter ones).
        verdicts: how ``prefix="none"`` decides: ``"dichotomy"`` over the whole path, or
            ``"gallop"``, the prefix search stopped at its first hit (module docstring).
        verdict_level: level of the first cells of a dichotomy (from the path's start).
        verdict_probe_level: failing cells of a dichotomy from this level on probe their
            centre with the tolerance margin.
        verdict_cells: cells of a path's cover checked in its first round of a dichotomy,
            twice as many each round after (up to ``chunk``).
    """

    levels_above: int = 4
    levels_below: int = 5
    start_level: int = 1
    cells_per_round: int = 3
    chunk: int = 16
    node_clearance: float = 0.5
    probe_first: bool = True
    probe_above: bool = True
    verdicts: Literal["dichotomy", "gallop"] = "dichotomy"
    verdict_level: int = 3
    verdict_probe_level: int = 2
    verdict_cells: int = 4

    def __post_init__(self) -> None:
        if self.verdicts not in ("dichotomy", "gallop"):
            raise ValueError(f"verdicts must be 'dichotomy' or 'gallop', got {self.verdicts!r}")
        if not -self.levels_below <= self.verdict_level <= self.levels_above:
            raise ValueError(
                f"verdict_level must be in [-levels_below, levels_above] = "
                f"[{-self.levels_below}, {self.levels_above}], got {self.verdict_level}"
            )
        if not 0 <= self.levels_above <= 20 or not 0 <= self.levels_below <= 20:
            raise ValueError(
                f"levels_above and levels_below must be in [0, 20], got {self.levels_above}, "
                f"{self.levels_below}"
            )
        if not -self.levels_below <= self.start_level <= self.levels_above:
            raise ValueError(
                f"start_level must be in [-levels_below, levels_above] = [{-self.levels_below}, "
                f"{self.levels_above}], got {self.start_level}"
            )
        if not 0 <= self.node_clearance <= 1:
            raise ValueError(f"node_clearance must be in [0, 1], got {self.node_clearance}")
        if not 1 <= self.verdict_cells <= self.chunk:
            raise ValueError(
                f"need 1 <= verdict_cells <= chunk, got {self.verdict_cells}, {self.chunk}"
            )
        if not 2 <= self.cells_per_round <= self.chunk:
            raise ValueError(
                f"need 2 <= cells_per_round <= chunk, got {self.cells_per_round}, {self.chunk}"
            )


class ContinuousPathValidation(PathValidation):
    """Certify local paths collision free without inflating the robot (module docstring).

    Args:
        checker: the validity checker; its security margin ``M`` (the user's, 0 by default)
            is the clearance certified along accepted edges.
        resolution: base cell length on straight paths, natural-metric metres; the longest
            valid prefix is exact to within it.
        options: the ladder and the search (:class:`ContinuousOptions`).
    """

    kind = "continuous"

    @property
    def certified(self) -> bool:
        return True

    def __init__(
        self,
        checker: CollisionChecker,
        resolution: float,
        options: ContinuousOptions | None = None,
    ) -> None:
        super().__init__(checker, resolution)
        self.options = options or ContinuousOptions()
        kappa = self.space.point_speed
        if not np.isfinite(kappa):
            raise ValueError(
                "continuous validation needs a point-speed bound of the configuration space "
                "(ConfigurationSpace(lever_arms=...)); use discretized validation otherwise"
            )
        #: margin certifying one base cell (m), and the clearance below which a contact counts
        self.base_margin = certified_margin(self.resolution, kappa)
        self.tolerance = self.base_margin / 2.0**self.options.levels_below
        # the pool of every margin of the ladder now (3–40 ms on the shipped problems), not
        # inside the first solve that needs it
        for k in range(-self.options.levels_below, self.options.levels_above + 1):
            checker.pool_for(self.margin(k))

    def margin(self, level: int) -> float:
        """Security margin (m) of the checks certifying cells of ``level``."""
        return self.checker.security_margin + self.base_margin * 2.0**level

    def describe(self) -> dict[str, Any]:
        return {
            **super().describe(),
            "tolerance": self.tolerance,
            "verdicts": self.options.verdicts,
            "margins": [
                self.margin(k)
                for k in range(-self.options.levels_below, self.options.levels_above + 1)
            ],
        }

    def samples(self, paths: LocalPaths) -> np.ndarray:
        """Number of base cells ``n`` of each local path (0 for a path that does not move)."""
        speed = paths.speed_bound()
        bad = ~np.isfinite(speed) & (paths.length > 0)
        if bad.any():
            raise ValueError(
                f"local path {int(np.flatnonzero(bad)[0])} ({paths.kind}) has no finite "
                "point-speed bound: it cannot be certified"
            )
        step = self.resolution * self.space.point_speed
        return np.ceil(paths.length * np.where(bad, 0.0, speed) / step - 1e-9).astype(np.int64)

    def _base_cells(self, paths: LocalPaths) -> tuple[np.ndarray, np.ndarray]:
        """Base cells ``n`` of each path and their length in its parameter ``t``."""
        n = self.samples(paths)
        return n, np.where(n > 0, paths.length / np.maximum(n, 1), 0.0)

    def _check(self, Q: np.ndarray, level: np.ndarray | int) -> np.ndarray:
        """Collision flags of ``Q``, row ``i`` at the margin of ``level[i]`` (or of ``level``
        for all): one batched call per level present."""
        if np.isscalar(level):
            return self.checker.collisions(Q, margin=self.margin(int(level)))
        low, high = level.min(), level.max()
        if low == high:
            return self.checker.collisions(Q, margin=self.margin(int(low)))
        hits = np.zeros(len(Q), dtype=bool)
        for k in np.flatnonzero(np.bincount(level - low)) + low:
            rows = level == k
            hits[rows] = self.checker.collisions(Q[rows], margin=self.margin(int(k)))
        return hits

    def validate(self, paths: LocalPaths, prefix: Prefix = "longest") -> EdgeResults:
        """Longest certified prefix of each local path (the start of each is assumed valid),
        or what ``prefix`` asks for (module docstring)."""
        if prefix not in PREFIXES:
            raise ValueError(f"prefix must be one of {PREFIXES}, got {prefix!r}")
        opt = self.options
        if prefix == "none" and opt.verdicts == "dichotomy":
            return self._verdicts(paths)
        bottom, top = -opt.levels_below, opt.levels_above
        n, width = self._base_cells(paths)
        K = len(paths)
        c = np.zeros(K)  # certified prefix, in base cells
        end = n.astype(float)  # stop when c reaches it: n, or one cell before a known hit
        back = 0.5 * opt.node_clearance  # back-off of a stopped edge's end, in base cells
        centre = np.zeros(K)  # centre of the last cell certified
        level = np.full(K, opt.start_level, dtype=np.int64)
        cells = np.full(K, opt.cells_per_round, dtype=np.int64)
        alive = np.flatnonzero(n > 0)
        probe = np.full(K, np.nan)  # a failing centre to probe with the next round's cells
        probed = np.full(K, np.nan)  # the last point probed (not probed twice)
        if prefix == "none" and alive.size:  # the end: most invalid extensions stop there
            end[alive[self._check(paths.Q1[alive], bottom)]] = 0.0
            alive = alive[end[alive] > 0.0]
        elif opt.probe_first and alive.size:
            u = np.minimum(1.0, end[alive])
            end[alive[self._check(paths.eval(alive, u * width[alive]), bottom)]] = 0.0
            probed[alive] = u
            alive = alive[end[alive] > 0.0]
        while alive.size:
            # this round's cells, consecutive from c: cells[e] − 1 at the edge's level and a
            # scout one level up (ahead of the others); those starting beyond the end dropped
            counts = cells[alive]
            edge = np.repeat(alive, counts)
            first = np.cumsum(counts) - counts
            i = np.arange(edge.size) - np.repeat(first, counts)
            scout = (i == np.repeat(counts - 1, counts)) & (level[edge] < top)
            cell_top = level[edge] + scout
            size = 2.0**cell_top
            offset = np.cumsum(size) - size
            a = c[edge] + offset - np.repeat(offset[first], counts)
            keep = (a < end[edge] - 1e-12) | (i == 0)
            if not keep.all():
                edge, i, cell_top, a = edge[keep], i[keep], cell_top[keep], a[keep]
                size, scout = size[keep], scout[keep]
                counts = np.bincount(np.searchsorted(alive, edge), minlength=alive.size)
                first = np.cumsum(counts) - counts
            b = np.minimum(a + size, end[edge])
            s = 0.5 * (a + b)
            cell_level = np.clip(np.ceil(np.log2(b - a) - 1e-12), bottom, cell_top)
            asked = alive[np.isfinite(probe[alive])]
            rows = np.concatenate([edge, asked])
            fails = self._check(
                paths.eval(rows, np.concatenate([s, probe[asked]]) * width[rows]),
                np.concatenate([cell_level.astype(np.int64), np.full(asked.size, bottom)]),
            )
            hit = asked[fails[edge.size :]]
            stop = probe[hit] - 1.0 + back if prefix == "longest" else c[hit]
            end[hit] = np.minimum(end[hit], stop)
            probed[asked], probe[asked] = probe[asked], np.nan
            fails = fails[: edge.size]
            # first failing cell of each edge (counts[j] where none fails)
            f = np.minimum.reduceat(np.where(fails, i, np.repeat(counts, counts)), first)
            passed = f > 0
            last = first[passed] + f[passed] - 1
            c[alive[passed]], centre[alive[passed]] = b[last], s[last]
            # all passed: one level up; only the scout failed: same level; both with twice as
            # many cells next round
            where = first + np.minimum(f, counts - 1)
            clean = f == counts
            scouted = clean | ((f == counts - 1) & scout[where])
            up = alive[scouted]
            level[alive[clean]] = np.maximum(level[alive[clean]], cell_top[where[clean]])
            cells[up] = np.minimum(2 * cells[up], opt.chunk)
            # another cell failed: stop at the bottom level, else bisect (half the level, half
            # the cells) and probe the failing centre with the next round's cells
            down, where = alive[~scouted], where[~scouted]
            grazing = cell_level[where] <= bottom
            end[down[grazing]] = c[down[grazing]]
            down, where = down[~grazing], where[~grazing]
            level[down] = cell_level[where].astype(np.int64) - 1
            cells[down] = np.maximum(cells[down] // 2, opt.cells_per_round)
            ask = (s[where] != probed[down]) & (opt.probe_above | (cell_level[where] <= 0))
            probe[down[ask]] = s[where][ask]
            alive = alive[c[alive] < end[alive] - 1e-12]
        valid = (n == 0) | (c >= n - 1e-12)
        # a stopped edge ends where its clearance is at least node_clearance·m₀ (or its last
        # cell's margin): planners add nodes there, and extend from them along the obstacle
        c = np.where(valid, c, np.maximum(c - back, centre))
        t = np.where(valid, paths.length, np.minimum(c, n) * width)
        q = paths.eval(np.arange(K), t)
        q[valid] = paths.Q1[valid]
        return EdgeResults(t, q, paths.length.copy())

    def _verdicts(self, paths: LocalPaths) -> EdgeResults:
        """Whether each local path is valid, by a dichotomy over all of it (module
        docstring); ``t`` is the path's length or 0."""
        opt = self.options
        bottom, top = -opt.levels_below, opt.levels_above
        n, width = self._base_cells(paths)
        bad = np.zeros(len(paths), dtype=bool)
        alive = np.flatnonzero(n > 0)
        if alive.size:
            bad[alive[self._check(paths.Q1[alive], bottom)]] = True
            alive = alive[~bad[alive]]
        # the cover of [0, n] in base cells: bounds of cells 2^L, 2^L, 2^(L+1), ... 2^top
        sizes, total, longest = [], 0.0, float(n[alive].max()) if alive.size else 0.0
        while total < longest:
            size = 2.0 ** min(top, opt.verdict_level + max(len(sizes) - 1, 0))
            sizes.append(size)
            total += size
        bounds = np.concatenate([[0.0], np.cumsum(sizes)])
        cover = np.searchsorted(bounds, n, side="left")  # cells of each path's cover
        done = np.zeros(len(paths), dtype=np.int64)  # cells of the cover checked so far
        window = opt.verdict_cells
        edge, a, b = np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros(0)
        probe_edge, probe = np.zeros(0, dtype=np.int64), np.zeros(0)
        while True:
            # the next cells of the cover of each path still valid, twice as many each round
            alive = alive[~bad[alive] & (done[alive] < cover[alive])]
            counts = np.minimum(window, cover[alive] - done[alive])
            window = min(2 * window, opt.chunk)
            more = np.repeat(alive, counts)
            j = np.arange(more.size) - np.repeat(np.cumsum(counts) - counts, counts) + done[more]
            done[alive] += counts
            edge = np.concatenate([edge, more])
            a = np.concatenate([a, bounds[j]])
            b = np.concatenate([b, np.minimum(bounds[j + 1], n[more])])
            if not edge.size:
                break
            s = 0.5 * (a + b)
            level = np.clip(np.ceil(np.log2(b - a) - 1e-12), bottom, top).astype(np.int64)
            rows = np.concatenate([edge, probe_edge])
            fails = self._check(
                paths.eval(rows, np.concatenate([s, probe]) * width[rows]),
                np.concatenate([level, np.full(probe.size, bottom)]),
            )
            bad[probe_edge[fails[edge.size :]]] = True
            fails = fails[: edge.size]
            bad[edge[fails & (level <= bottom)]] = True
            split = fails & ~bad[edge]
            edge, a, b, s, level = edge[split], a[split], b[split], s[split], level[split]
            asks = level >= opt.verdict_probe_level
            probe_edge, probe = edge[asks], s[asks]
            edge = np.concatenate([edge, edge])
            a, b = np.concatenate([a, s]), np.concatenate([s, b])
        t = np.where(bad, 0.0, paths.length)
        q = paths.Q0.copy()
        q[~bad] = paths.Q1[~bad]
        return EdgeResults(t, q, paths.length.copy())
