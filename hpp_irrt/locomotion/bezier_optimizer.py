"""BEZIER_OPTIMIZER (paper §4.2, step 2, Fig. 6): a walkable Bézier path along a 2-D path.

The planner's path ``P_linear`` is a polyline of positions (straight local paths of the
character's enclosing cylinder, :mod:`.position_space`). Its first ``horizon`` metres are
first pulled taut (a tree path zigzags, and after the tree is re-rooted it may start by
going back to the node the character was joined to): from each waypoint, the farthest one
joined by a valid straight segment of the position problem is the next. Intermediate
configurations are
made at its waypoints — the position, heading the bisector of the two segments (the last:
the last segment's direction) — and cubic Bézier curves are laid between them
(:class:`~hpp_irrt.steering.bezier.BezierSteering`, forward only, curvature-bounded, heading
= tangent), greedily: from the current configuration, the farthest waypoint joined by a
curve — arriving along the bisector, or else along the chord — that is within the
curvature bound and collision free for the character's box (first checked, all candidates
in one call, for the enclosing cylinder at the position problem's coarser resolution: a
curve clear for the cylinder is clear for the box; the box's own validation is run only
where none is)
(validated by the problem's path validation, a few candidates per batched call) is the
next one. Where no curve works from a waypoint, the character stops there, turns in place
toward the next waypoint and walks the straight segment — free for the box at any heading,
since it is free for the enclosing cylinder.

The first curve starts at the character's configuration with its heading: when it is
walking (``moving``), a start that needs a turn in place is refused (``None``: the caller
brakes first); at rest, the character turns in place first when the way lies more than
``max_start_angle`` off its heading.

Only the first ``horizon`` metres of the polyline are optimised (the part the next
iteration's trajectory can reach; the rest is planned again by the next iteration).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from ..problem import Problem
from ..steering.bezier import BezierOptions, BezierPaths, BezierSteering
from ..steering.path import Path

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class BezierOptimizerOptions:
    """Options of :func:`bezier_path`.

    Attributes:
        max_curvature: curvature bound of the curves (1/m; 2.5: a 0.4 m radius, walked at
            up to 0.4 m/s by the default limits — TOPPRA slows the character down in tight
            curves); ``None``: the problem's Bézier steering's bound.
        horizon: length (m) of the polyline optimised.
        group: candidate curves validated per batched call.
        max_start_angle: at rest, a way more than this off the heading (rad) starts with a
            turn in place.
        min_segment: polyline segments shorter than this (m) are merged.
        min_turn_length: a last segment shorter than this (m) that needs a turn in place of
            more than 60° is not walked (the character stops short rather than turning
            round for a few centimetres).
    """

    max_curvature: float | None = 2.5
    horizon: float = 2.5
    group: int = 2
    max_start_angle: float = float(np.radians(45.0))
    min_segment: float = 0.02
    min_turn_length: float = 0.25


@dataclass
class BezierResult:
    """A walkable path and how it was made: curves laid, turns in place, fallback segments,
    candidates validated."""

    path: Path
    curves: int = 0
    turns: int = 0
    straight: int = 0
    validated: int = 0


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 0, n, 1.0)


def truncate(polyline: np.ndarray, length: float, min_segment: float) -> np.ndarray:
    """The first ``length`` metres of ``polyline`` (cut inside a segment), short segments
    merged."""
    W = np.asarray(polyline, dtype=float)
    keep = [0]
    for i in range(1, len(W)):
        if np.linalg.norm(W[i] - W[keep[-1]]) >= min_segment or i == len(W) - 1:
            keep.append(i)
    W = W[keep]
    if len(W) >= 2 and np.linalg.norm(W[-1] - W[-2]) < min_segment and len(W) > 2:
        W = np.delete(W, -2, axis=0)
    seg = np.linalg.norm(np.diff(W, axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    if cum[-1] <= length:
        return W
    k = int(np.searchsorted(cum, length))
    u = (length - cum[k - 1]) / max(seg[k - 1], 1e-12)
    return np.vstack([W[:k], W[k - 1] + u * (W[k] - W[k - 1])])


def waypoint_headings(W: np.ndarray) -> np.ndarray:
    """Unit headings at the waypoints: the bisector of the two segments inside, the
    segment's direction at the ends."""
    d = _unit(np.diff(W, axis=0))
    h = np.empty_like(W)
    h[0], h[-1] = d[0], d[-1]
    if len(W) > 2:
        mid = d[:-1] + d[1:]
        bad = np.linalg.norm(mid, axis=1) < 1e-9  # a U-turn: the outgoing direction
        mid[bad] = d[1:][bad]
        h[1:-1] = _unit(mid)
    return h


class BezierOptimizer:
    """Lays walkable Bézier paths along 2-D polylines of ``position`` (the position problem
    of :func:`~.position_space.position_problem`) in a planar ``problem``."""

    def __init__(
        self,
        problem: Problem,
        position: Problem,
        options: BezierOptimizerOptions | None = None,
    ) -> None:
        problem.space.require_planar_root("the Bézier optimiser")
        self.problem, self.position = problem, position
        self.options = options if options is not None else BezierOptimizerOptions()
        curvature = self.options.max_curvature
        if curvature is None:
            steering = getattr(problem.steering, "options", None)
            curvature = getattr(steering, "max_curvature", BezierOptions().max_curvature)
        self.steering = BezierSteering(
            problem.space, BezierOptions(max_curvature=float(curvature), backward=False)
        )

    def _config(self, xy: np.ndarray, heading: np.ndarray) -> np.ndarray:
        return np.array([xy[0], xy[1], heading[0], heading[1]])

    def _straight(self, q: np.ndarray, xy: np.ndarray) -> tuple[list[BezierPaths], np.ndarray]:
        """Turn in place at ``q`` toward ``xy`` (if needed), then the straight segment."""
        heading = _unit(xy - q[:2])
        parts = []
        if np.dot(heading, q[2:4]) < 1.0 - 1e-12:
            parts.append(self.steering.turns(q[None], heading[None]))
        a = q.copy()
        a[2:4] = heading
        b = self._config(xy, heading)
        line, _ = self.steering.steer(a[None], b[None])
        parts.append(line)
        return parts, b

    def cylinder_free(self, curves: BezierPaths) -> np.ndarray:
        """Which curves keep the enclosing cylinder clear of obstacles (then the box is
        clear at every heading): positions every ``resolution`` of the position problem
        along each curve (its control polygon bounds its length), checked with that
        problem's certified margin — one batched call, a few times fewer checks than the
        box's validation at its finer resolution."""
        position = self.position
        polygon = np.linalg.norm(np.diff(curves.P, axis=1), axis=-1).sum(axis=1)
        counts = np.maximum(2, np.ceil(polygon / position.resolution).astype(int) + 1)
        edge = np.repeat(np.arange(len(curves)), counts)
        start = np.repeat(np.cumsum(counts) - counts, counts)
        u = (np.arange(edge.size) - start) / (counts[edge] - 1)
        xy = curves.eval(edge, u * curves.length[edge])[:, :2]
        hits = position.checker.collisions(xy)
        return ~np.bincount(edge, weights=hits, minlength=len(curves)).astype(bool)

    def taut(self, W: np.ndarray) -> np.ndarray:
        """``W`` with the waypoints that a valid straight segment can skip removed (from
        each waypoint, the farthest one joined; ``group`` candidates per batched call)."""
        keep, i = [0], 0
        steering, validation = self.position.steering, self.position.path_validation
        while i < len(W) - 1:
            ks = np.arange(len(W) - 1, i + 1, -1)
            nxt = i + 1
            for a in range(0, ks.size, self.options.group):
                group = ks[a : a + self.options.group]
                paths, _ = steering.steer(np.repeat(W[i][None], group.size, 0), W[group])
                valid = validation.validate(paths, "none").valid
                if valid.any():
                    nxt = int(group[np.argmax(valid)])
                    break
            keep.append(nxt)
            i = nxt
        return W[keep]

    def optimize(self, q0: np.ndarray, polyline: np.ndarray, moving: bool) -> BezierResult | None:
        """A walkable path from configuration ``q0`` along ``polyline`` (positions, the first
        at ``q0``'s); ``None`` if ``moving`` and the path cannot start along ``q0``'s
        heading."""
        opt = self.options
        W = truncate(np.vstack([q0[:2], np.asarray(polyline)[1:]]), opt.horizon, opt.min_segment)
        W = self.taut(W)
        result = BezierResult(Path(self.problem.space, q0[None]))
        if len(W) < 2 or np.linalg.norm(W[-1] - W[0]) < opt.min_segment:
            return result
        H = waypoint_headings(W)
        Q = np.column_stack([W, H])
        parts: list[BezierPaths] = []
        q, i = np.asarray(q0, dtype=float).copy(), 0
        if not moving:
            way = _unit(W[1] - W[0])
            if np.arccos(np.clip(np.dot(way, q[2:4]), -1.0, 1.0)) > opt.max_start_angle:
                parts.append(self.steering.turns(q[None], way[None]))
                result.turns += 1
                q[2:4] = way
        while i < len(W) - 1:
            ks = np.arange(len(W) - 1, i, -1)
            # each waypoint: arriving along its bisector, or along the chord from q
            ends = np.vstack([Q[ks], np.column_stack([W[ks], _unit(W[ks] - q[:2])])])
            curves, feasible = self.steering.steer(np.repeat(q[None], len(ends), 0), ends)
            order = np.flatnonzero(feasible)
            order = order[np.argsort(order % ks.size, kind="stable")]  # farthest first
            chosen = None
            if order.size:
                clear = self.cylinder_free(curves.take(order))
                result.validated += order.size
                if clear.any():
                    chosen = int(order[np.argmax(clear)])
                    order = order[:0]
            for a in range(0, order.size, opt.group):
                group = order[a : a + opt.group]
                valid = self.problem.path_validation.validate(curves.take(group), "none").valid
                result.validated += group.size
                if valid.any():
                    chosen = int(group[np.argmax(valid)])
                    break
            if chosen is not None:
                parts.append(curves.take(np.array([chosen])))
                result.curves += 1
                i = int(ks[chosen % ks.size])
                q = ends[chosen].copy()
                continue
            if moving and i == 0:
                return None
            chord = W[i + 1] - q[:2]
            short = np.linalg.norm(chord) < opt.min_turn_length and i + 1 == len(W) - 1
            if short and np.dot(_unit(chord), q[2:4]) < 0.5:
                break
            straight, q = self._straight(q, W[i + 1])
            parts += straight
            result.turns += len(straight) - 1
            result.straight += 1
            i += 1
        if parts:
            result.path = Path(self.problem.space, local_paths=BezierPaths.concatenate(parts))
        return result
