"""Pieces of the root curve and their batched evaluation.

A piece is a curve ``σ ∈ [0, length] ↦ (x, y, θ)`` (θ unwrapped) with its root
configurations and the planned path's parameter it stands for:

* :class:`PathSpan` — the planned path itself on ``[a, b]``, where its tangent is
  continuous, through the path's own ``eval_many``. Coordinates are read with the space's
  Lie-group ``difference`` from knots every ``KNOT_STEP`` of parameter (so no rotation
  between a knot and a point reaches π); derivatives are central differences of
  ``eval_many`` taken inside the span (exact on a geodesic segment up to rounding: ~1e-10 on
  the tangent, ~1e-6 on its rate), so a span never mixes the two sides of a corner. For a
  ``translation2d`` root the heading is the direction of the tangent.
* :class:`CornerBlend` — a quintic Hermite curve in coordinates; configurations are
  ``q_corner ⊕ (p − p_corner)`` (the space's ``integrate``).
* :class:`TurnInPlace` — a turn on the spot, parameter length ``weight·|Δθ|``.

Each kind has a batch evaluator (:class:`PieceBatch`) that evaluates many pieces of that
kind in a few vectorised calls (one ``eval_many`` for all the spans of a section, one
``einsum`` for all its blends): a dense polyline makes hundreds of pieces. Batched
Lie-group calls go ``CHUNK`` rows at a time: the space builds a replicated model per batch
size, whose cost grows with the size (~0.5 ms per copy), so small batches keep a fresh
space cheap.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from functools import cached_property
from math import comb
from typing import ClassVar

import numpy as np

from ..spaces.configuration_space import ConfigurationSpace

#: Rows per batched Lie-group call.
CHUNK = 64
#: Spacing of the knots coordinates are read from (path parameter units).
KNOT_STEP = 0.05
#: Central-difference steps of tangents and of their rates (path parameter units).
TANGENT_STEP = 1e-5
RATE_STEP = 1e-4


def chunked(fn: Callable[..., np.ndarray], *arrays: np.ndarray) -> np.ndarray:
    """``fn(*arrays)`` computed ``CHUNK`` rows at a time."""
    n = len(arrays[0])
    if n <= CHUNK:
        return fn(*arrays)
    return np.concatenate([fn(*(a[i : i + CHUNK] for a in arrays)) for i in range(0, n, CHUNK)])


def wrap(a: np.ndarray) -> np.ndarray:
    """Angles wrapped to ``[−π, π)``."""
    return np.mod(a + np.pi, 2 * np.pi) - np.pi


def _stencil(length: np.ndarray, sigma: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Central difference points ``σ ± h`` moved inside ``[0, length]`` (row-wise)."""
    h = np.minimum(h, 0.25 * length)
    lo = np.clip(sigma - h, 0.0, length - 2 * h)
    return lo, lo + 2 * h


def path_tangents(path: object, a: np.ndarray, length: np.ndarray, sigma: np.ndarray):
    """``dq/ds`` of ``path`` at ``a + σ``, by central differences inside ``[a, a + length]``."""
    lo, hi = _stencil(length, sigma, TANGENT_STEP)
    n = len(sigma)
    q = chunked(path.eval_many, np.concatenate([a + lo, a + hi]))
    return chunked(path.space.differences, q[:n], q[n:]) / (hi - lo)[:, None]


def path_tangent_rates(path: object, a: np.ndarray, length: np.ndarray, sigma: np.ndarray):
    """``d²q/ds²`` of ``path`` at ``a + σ`` (central differences of :func:`path_tangents`)."""
    lo, hi = _stencil(length, sigma, RATE_STEP)
    n = len(sigma)
    two = np.concatenate
    d = path_tangents(path, two([a, a]), two([length, length]), two([lo, hi]))
    return (d[n:] - d[:n]) / (hi - lo)[:, None]


def _bernstein(u: np.ndarray, degree: int, order: int) -> np.ndarray:
    """Values (or derivatives of order ``order``) of the Bernstein polynomials: ``(n, d+1)``."""
    n = degree - order
    base = np.stack([comb(n, i) * (1 - u) ** (n - i) * u**i for i in range(n + 1)], axis=-1)
    if order == 0:
        return base
    # d^k/du^k Σ b_i B_i = n!/(n-k)! Σ Δ^k b_i B_{i,n-k}: the forward-difference matrix.
    diff = np.eye(degree + 1)
    for _ in range(order):
        diff = diff[1:] - diff[:-1]
    scale = np.prod(np.arange(degree, degree - order, -1))
    return scale * base @ diff


class PieceBatch(ABC):
    """Pieces of one kind evaluated together: query row ``i`` is piece ``idx[i]`` at
    ``sigma[i]`` (clipped to the piece)."""

    def __init__(self, pieces: list) -> None:
        self.pieces = pieces
        self.lengths = np.array([p.length for p in pieces], dtype=float)

    def _clip(self, idx: np.ndarray, sigma: np.ndarray) -> np.ndarray:
        return np.clip(np.asarray(sigma, dtype=float), 0.0, self.lengths[idx])

    @abstractmethod
    def coordinates(self, idx: np.ndarray, sigma: np.ndarray, order: int = 0) -> np.ndarray:
        """``(x, y, θ)`` (order 0) or its derivatives in σ: ``(n, 3)``."""

    @abstractmethod
    def configurations(self, idx: np.ndarray, sigma: np.ndarray) -> np.ndarray:
        """Root configurations in the path's space: ``(n, nq)``."""

    @abstractmethod
    def path_parameter(self, idx: np.ndarray, sigma: np.ndarray) -> np.ndarray:
        """The planned path's parameter each query stands for: ``(n,)``."""


class RootPiece(ABC):
    """A piece ``σ ∈ [0, length]`` of the root curve (evaluated through its batch type)."""

    kind: ClassVar[str] = "piece"
    batch_type: ClassVar[type[PieceBatch]]
    length: float

    @cached_property
    def _alone(self) -> PieceBatch:
        return self.batch_type([self])

    def _rows(self, sigma) -> tuple[np.ndarray, np.ndarray]:
        sigma = np.atleast_1d(np.asarray(sigma, dtype=float))
        return np.zeros(sigma.size, dtype=int), sigma

    def coordinates(self, sigma, order: int = 0) -> np.ndarray:
        """``(x, y, θ)`` (order 0) or its derivatives in σ at ``sigma``: ``(n, 3)``."""
        return self._alone.coordinates(*self._rows(sigma), order)

    def configurations(self, sigma) -> np.ndarray:
        """Root configurations in the path's space at ``sigma``: ``(n, nq)``."""
        return self._alone.configurations(*self._rows(sigma))

    def path_parameter(self, sigma) -> np.ndarray:
        """The planned path's parameter that ``sigma`` stands for."""
        return self._alone.path_parameter(*self._rows(sigma))


class PathSpan(RootPiece):
    """The path on ``[a, a + length]``, where its tangent is continuous.

    ``knots`` (relative to ``a``, the first at or below 0) with their configurations and
    coordinates, from which coordinates are read. Made by :meth:`spans` (all the spans of a
    path at once) or :meth:`trimmed`."""

    kind = "path"

    def __init__(
        self,
        path: object,
        a: float,
        length: float,
        knots: np.ndarray,
        knot_q: np.ndarray,
        knot_coords: np.ndarray,
    ) -> None:
        self.path, self.a, self.length = path, float(a), float(length)
        self.b = self.a + self.length
        self.space = path.space
        self.translation = self.space.nq == 2
        self.knots, self.knot_q, self.knot_coords = knots, knot_q, knot_coords

    @classmethod
    def spans(cls, path: object, cuts: np.ndarray, theta0: float | None) -> list[PathSpan]:
        """The spans between consecutive ``cuts`` (path parameters), θ continuous across
        them (``theta0`` at the start, or the start configuration's own in ``(−π, π]``); for a
        ``translation2d`` root the heading is the tangent's, and jumps at the cuts by the
        short way."""
        space = path.space
        a, b = np.asarray(cuts[:-1], dtype=float), np.asarray(cuts[1:], dtype=float)
        counts = np.maximum(1, np.ceil((b - a) / KNOT_STEP).astype(int))
        owner = np.repeat(np.arange(len(a)), counts)
        first = np.concatenate([[0], np.cumsum(counts)[:-1]])
        local = (np.arange(owner.size) - first[owner]) * (b - a)[owner] / counts[owner]
        knots_q = chunked(path.eval_many, a[owner] + local)
        ends_q = chunked(path.eval_many, b)
        neutral = np.repeat(space.neutral()[None], len(knots_q), 0)
        xy = chunked(space.differences, neutral, knots_q)[:, :2]
        if space.nq == 2:
            head = path_tangents(path, a[owner], (b - a)[owner], local)
            theta = np.arctan2(head[:, 1], head[:, 0])
            d_end = path_tangents(path, a, b - a, b - a)
            end_head = np.arctan2(d_end[:, 1], d_end[:, 0])
            theta = _unwrap_spans(theta, end_head, first, counts, theta0)
        else:
            nxt = np.concatenate([knots_q[1:], ends_q[-1:]])
            steps = chunked(space.differences, knots_q, nxt)[:, 2]
            start = float(space.difference(space.neutral(), knots_q[0])[2])
            start = start if theta0 is None else theta0
            theta = start + np.concatenate([[0.0], np.cumsum(steps[:-1])])
        coords = np.column_stack([xy, theta])
        return [
            cls(path, a[i], b[i] - a[i], local[sl], knots_q[sl], coords[sl])
            for i, sl in enumerate(slice(f, f + c) for f, c in zip(first, counts, strict=True))
        ]

    def trimmed(self, head: float, tail: float) -> PathSpan | None:
        """This span without its first ``head`` and last ``tail`` of parameter (the same
        knots: nothing is evaluated again)."""
        length = self.length - head - tail
        if length <= 1e-9:
            return None
        keep = max(0, int(np.searchsorted(self.knots, head, side="right")) - 1)
        return PathSpan(
            self.path,
            self.a + head,
            length,
            self.knots[keep:] - head,
            self.knot_q[keep:],
            self.knot_coords[keep:],
        )

    @property
    def start_heading(self) -> float:
        return float(self.coordinates(np.array([0.0]))[0, 2])

    @property
    def end_heading(self) -> float:
        return float(self.coordinates(np.array([self.length]))[0, 2])


def _unwrap_spans(
    theta: np.ndarray, end_head: np.ndarray, first: np.ndarray, counts: np.ndarray, theta0
) -> np.ndarray:
    """Tangent headings of the knots of consecutive spans, unwrapped within each span and
    from one span to the next by the short way (a turn in place)."""
    out = np.empty_like(theta)
    current = theta[0] if theta0 is None else theta0
    for f, c, e in zip(first, counts, end_head, strict=True):
        seg = theta[f : f + c]
        start = current + float(wrap(np.array([seg[0] - current]))[0])
        out[f : f + c] = start + np.concatenate([[0.0], np.cumsum(wrap(np.diff(seg)))])
        current = out[f + c - 1] + float(wrap(np.array([e - out[f + c - 1]]))[0])
    return out


class SpanBatch(PieceBatch):
    """Spans of one path, in increasing order of parameter."""

    def __init__(self, pieces: list[PathSpan]) -> None:
        super().__init__(pieces)
        self.path = pieces[0].path
        if any(p.path is not self.path for p in pieces):
            raise ValueError("a batch of spans must come from one path")
        self.space = self.path.space
        self.translation = pieces[0].translation
        self.a = np.array([p.a for p in pieces])
        counts = np.array([len(p.knots) for p in pieces])
        self.first = np.concatenate([[0], np.cumsum(counts)[:-1]])
        self.last = self.first + counts - 1
        self.knots = np.concatenate([p.a + p.knots for p in pieces])
        if np.any(np.diff(self.knots) < 0):
            raise ValueError("spans of a batch must be in increasing order of parameter")
        self.knot_q = np.concatenate([p.knot_q for p in pieces])
        self.knot_coords = np.concatenate([p.knot_coords for p in pieces])

    def _tangents(self, idx, sigma):
        return path_tangents(self.path, self.a[idx], self.lengths[idx], sigma)

    def _rates(self, idx, sigma):
        return path_tangent_rates(self.path, self.a[idx], self.lengths[idx], sigma)

    def coordinates(self, idx, sigma, order=0):
        sigma = self._clip(idx, sigma)
        if order == 0:
            s = self.a[idx] + sigma
            k = np.searchsorted(self.knots, s, side="right") - 1
            k = np.clip(k, self.first[idx], self.last[idx])
            d = chunked(self.space.differences, self.knot_q[k], chunked(self.path.eval_many, s))
            out = self.knot_coords[k].copy()
            out[:, :2] += d[:, :2]
            if self.translation:
                t = self._tangents(idx, sigma)
                out[:, 2] += wrap(np.arctan2(t[:, 1], t[:, 0]) - out[:, 2])
            else:
                out[:, 2] += d[:, 2]
            return out
        if order == 1:
            d = self._tangents(idx, sigma)
            if not self.translation:
                return d[:, :3]
            dd = self._rates(idx, sigma)
            speed2 = np.maximum(np.einsum("ij,ij->i", d, d), 1e-300)
            return np.column_stack([d, (d[:, 0] * dd[:, 1] - d[:, 1] * dd[:, 0]) / speed2])
        if order == 2:
            if not self.translation:
                return self._rates(idx, sigma)[:, :3]
            lo, hi = _stencil(self.lengths[idx], sigma, RATE_STEP)
            d = self.coordinates(np.concatenate([idx, idx]), np.concatenate([lo, hi]), 1)
            n = len(sigma)
            return (d[n:] - d[:n]) / (hi - lo)[:, None]
        raise ValueError(f"order {order} is not supported")

    def configurations(self, idx, sigma):
        return chunked(self.path.eval_many, self.a[idx] + self._clip(idx, sigma))

    def path_parameter(self, idx, sigma):
        return self.a[idx] + self._clip(idx, sigma)


PathSpan.batch_type = SpanBatch


class CornerBlend(RootPiece):
    """A quintic Hermite curve replacing the path on ``[s0, s0 + length]`` around a corner.

    ``control`` holds the 6 control points in coordinates; ``corner_q`` and
    ``corner_coords`` the corner configuration and its coordinates."""

    kind = "blend"

    def __init__(
        self,
        space: ConfigurationSpace,
        corner_q: np.ndarray,
        corner_coords: np.ndarray,
        control: np.ndarray,
        s0: float,
        length: float,
    ) -> None:
        self.space, self.corner_q, self.corner_coords = space, corner_q, corner_coords
        self.control, self.s0, self.length = control, float(s0), float(length)

    @classmethod
    def hermite(
        cls,
        space: ConfigurationSpace,
        corner_q: np.ndarray,
        corner_coords: np.ndarray,
        start: tuple[np.ndarray, np.ndarray, np.ndarray],
        end: tuple[np.ndarray, np.ndarray, np.ndarray],
        s0: float,
        length: float,
    ) -> CornerBlend:
        """The blend matching ``(p, p', p'')`` (derivatives in σ) at both ends."""
        (p0, d0, a0), (p1, d1, a1) = start, end
        h = length
        control = np.array(
            [
                p0,
                p0 + h * d0 / 5,
                p0 + 2 * h * d0 / 5 + h * h * a0 / 20,
                p1 - 2 * h * d1 / 5 + h * h * a1 / 20,
                p1 - h * d1 / 5,
                p1,
            ]
        )
        return cls(space, corner_q, corner_coords, control, s0, length)


class BlendBatch(PieceBatch):
    def __init__(self, pieces: list[CornerBlend]) -> None:
        super().__init__(pieces)
        self.space = pieces[0].space
        self.control = np.stack([p.control for p in pieces])
        self.s0 = np.array([p.s0 for p in pieces])
        self.corner_q = np.stack([p.corner_q for p in pieces])
        self.corner_coords = np.stack([p.corner_coords for p in pieces])

    def coordinates(self, idx, sigma, order=0):
        length = self.lengths[idx]
        basis = _bernstein(self._clip(idx, sigma) / length, 5, order)
        return np.einsum("mi,mij->mj", basis, self.control[idx]) / (length**order)[:, None]

    def configurations(self, idx, sigma):
        offset = self.coordinates(idx, sigma) - self.corner_coords[idx]
        if self.space.nq == 2:
            offset = offset[:, :2]
        return chunked(self.space.integrates, self.corner_q[idx], offset)

    def path_parameter(self, idx, sigma):
        return self.s0[idx] + self._clip(idx, sigma)


CornerBlend.batch_type = BlendBatch


class TurnInPlace(RootPiece):
    """A turn on the spot from heading ``theta0`` to ``theta1`` at configuration ``q``
    (corner ``s`` of the path); parameter length ``weight·|θ1 − θ0|``."""

    kind = "turn"

    def __init__(
        self, q: np.ndarray, xy: np.ndarray, theta0: float, theta1: float, weight: float, s: float
    ) -> None:
        self.q, self.xy = np.asarray(q, dtype=float), np.asarray(xy, dtype=float)
        self.theta0, self.theta1, self.s = float(theta0), float(theta1), float(s)
        self.length = weight * abs(self.theta1 - self.theta0)


class TurnBatch(PieceBatch):
    def __init__(self, pieces: list[TurnInPlace]) -> None:
        super().__init__(pieces)
        self.q = np.stack([p.q for p in pieces])
        self.xy = np.stack([p.xy for p in pieces])
        self.theta0 = np.array([p.theta0 for p in pieces])
        self.rate = (np.array([p.theta1 for p in pieces]) - self.theta0) / self.lengths
        self.s = np.array([p.s for p in pieces])

    def coordinates(self, idx, sigma, order=0):
        out = np.zeros((len(idx), 3))
        if order == 0:
            out[:, :2] = self.xy[idx]
            out[:, 2] = self.theta0[idx] + self.rate[idx] * self._clip(idx, sigma)
        elif order == 1:
            out[:, 2] = self.rate[idx]
        return out

    def configurations(self, idx, sigma):
        return self.q[idx].copy()

    def path_parameter(self, idx, sigma):
        return self.s[idx].copy()


TurnInPlace.batch_type = TurnBatch
