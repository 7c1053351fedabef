"""Distances between configurations (OMPL's ``StateSpace::distance``, HPP's ``Distance``).

A :class:`Distance` is a part of a problem, like its steering method: planners rank tree
nodes with it (``NEAREST``), label nodes with their distance to the goal, and pick the
``p`` nodes nearest to the user. It may be asymmetric — ``d(a → b)`` is the cost of going
from ``a`` to ``b`` — and it comes with a *lower-bounding embedding* when it has one: a map
``e`` to a Euclidean space with ``‖e(a) − e(b)‖ ≤ min(d(a → b), d(b → a))``, which lets
:mod:`hpp_irrt.spaces.nearest` answer exact nearest-neighbour queries through a KD-tree.

:class:`WeightedDistance` (m)
    ``d² = ‖W·(q1 ⊖ q0)‖²``, ``W = diag(1 for translations, w for rotations)``: for a rigid
    body ``d² = ‖Δp‖² + w²θ²``, θ the angle of the relative rotation and ``w`` the rotation
    weight in metres per radian. Symmetric. Embedding: ``W·x`` on vector coordinates,
    ``2w·a`` on a unit quaternion ``a`` (both signs stored by the index, since ``±a`` is one
    rotation: ``min ‖2w(a ∓ b)‖² = 8w²(1 − |a·b|) ≤ w²θ²``), ``w·(cos, sin)`` on an angle
    (``2w²(1 − cos Δθ) ≤ w²Δθ²``).

:class:`ForwardDistance` (m, planar roots only; paper §4.1)
    The displacement ``Δp`` is read in the body frame of ``q0`` (forward ``f``, lateral
    ``l``) and each part weighted by how slowly a walker covers it::

        d² = max(f, 0)² + (k_b·min(f, 0))² + (k_l·l)² + (w·Δθ)²

    With the walker's top speeds ``v_f`` (forward), ``v_b`` (backward), ``v_l`` (sideways)
    and ``ω`` (turning), the defaults ``k_b = v_f/v_b``, ``k_l = v_f/v_l`` and ``w = v_f/ω``
    make ``d / v_f`` the time of the move at top speed per axis: walking forward is cheapest,
    backward and sideways cost more, and turning weighs far more than the robot's radius
    would (``w = 1.5 m/rad`` with the gait library's limits, against 0.29 m). Asymmetric.
    Embedding: ``(m·x, m·y, w·cos θ, w·sin θ)`` with ``m = min(1, k_b, k_l)``.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ProblemError

if TYPE_CHECKING:
    from .configuration_space import ConfigurationSpace

#: Largest number of (row, column) pairs evaluated at once by ``pairwise`` (memory bound).
_PAIRWISE_CHUNK = 1 << 18


class Distance(ABC):
    """``d(a → b) ≥ 0`` between configurations of ``space`` (see the module docstring)."""

    #: name used in problem files and records
    kind: str = "distance"

    def __init__(self, space: ConfigurationSpace) -> None:
        self.space = space

    @abstractmethod
    def _broadcast(self, A: np.ndarray, B: np.ndarray) -> np.ndarray:
        """``d(A[..] → B[..])`` for broadcastable arrays of configurations (last axis nq)."""

    def __call__(self, a: np.ndarray, b: np.ndarray) -> float:
        """``d(a → b)``."""
        return float(self._broadcast(np.asarray(a, dtype=float), np.asarray(b, dtype=float)))

    def rows(self, A: np.ndarray, B: np.ndarray) -> np.ndarray:
        """``d(A[i] → B[i])`` for aligned rows, shape (K,)."""
        return self._broadcast(np.atleast_2d(A), np.atleast_2d(B))

    def pairwise(self, A: np.ndarray, B: np.ndarray) -> np.ndarray:
        """``D[i, j] = d(A[i] → B[j])``, shape (K, N): the same formula as :meth:`rows`, so a
        brute-force scan and a row-by-row check agree to the last bit."""
        A, B = np.atleast_2d(A), np.atleast_2d(B)
        if len(A) * len(B) <= _PAIRWISE_CHUNK:
            return self._broadcast(A[:, None, :], B[None, :, :])
        step = max(1, _PAIRWISE_CHUNK // max(len(A), 1))
        return np.concatenate(
            [
                self._broadcast(A[:, None, :], B[None, a : a + step, :])
                for a in range(0, len(B), step)
            ],
            axis=1,
        )

    def from_many(self, A: np.ndarray, b: np.ndarray) -> np.ndarray:
        """``d(A[i] → b)`` for every row of ``A``."""
        return self._broadcast(np.atleast_2d(A), np.asarray(b, dtype=float)[None, :])

    def to_many(self, a: np.ndarray, B: np.ndarray) -> np.ndarray:
        """``d(a → B[j])`` for every row of ``B``."""
        return self._broadcast(np.asarray(a, dtype=float)[None, :], np.atleast_2d(B))

    def embedding(self, Q: np.ndarray, all_signs: bool) -> tuple[np.ndarray, np.ndarray] | None:
        """Lower-bounding Euclidean embedding of ``Q``: ``(points, rows)`` — with both signs of
        a quaternion when ``all_signs`` (``rows`` maps points back to ``Q``) — or ``None``
        when the distance has none (the nearest-neighbour search is then a brute-force scan,
        O(N) distance evaluations per query)."""
        return None

    def lower_pairwise(self, A: np.ndarray, B: np.ndarray) -> np.ndarray | None:
        """A cheap lower bound of ``pairwise(A, B)**2`` (``None``: none) — what a brute-force
        scan uses to compute exact distances for a few candidates only."""
        return None

    def reversed(self) -> Distance:
        """The distance ``d'(a → b) = d(b → a)`` (itself when symmetric)."""
        return self if self.symmetric else ReversedDistance(self)

    @property
    def symmetric(self) -> bool:
        return True

    def describe(self) -> dict[str, Any]:
        """What a record needs to rebuild this distance."""
        return {"kind": self.kind}


class ReversedDistance(Distance):
    """``d(b → a)`` of another distance: how a tree grown from the goal ranks its nodes."""

    def __init__(self, base: Distance) -> None:
        super().__init__(base.space)
        self.base = base
        self.kind = base.kind

    def _broadcast(self, A, B):
        return self.base._broadcast(B, A)

    def embedding(self, Q, all_signs):
        return self.base.embedding(Q, all_signs)

    def lower_pairwise(self, A, B):
        low = self.base.lower_pairwise(B, A)
        return None if low is None else low.T

    def reversed(self) -> Distance:
        return self.base

    @property
    def symmetric(self) -> bool:
        return self.base.symmetric

    def describe(self) -> dict[str, Any]:
        return {**self.base.describe(), "reversed": True}


def _positive(what: str, **values: float) -> None:
    for name, value in values.items():
        if not (np.isfinite(value) and value > 0):
            raise ProblemError(f"{what}: {name} must be > 0, got {value}")


def _angle(ca, sa, cb, sb) -> np.ndarray:
    """Angle from the unit complex number (ca, sa) to (cb, sb), in (−π, π]."""
    return np.arctan2(ca * sb - sa * cb, ca * cb + sa * sb)


def _quaternion_angle(qa: np.ndarray, qb: np.ndarray) -> np.ndarray:
    """Angle of the relative rotation between unit quaternions (last axis 4), in [0, π]:
    ``4·atan2(‖a − s·b‖, ‖a + s·b‖)``, ``s`` the sign of ``a·b`` — computed from the
    differences themselves, so that nearby rotations keep full relative precision."""
    s = np.where((qa * qb).sum(-1) < 0.0, -1.0, 1.0)[..., None]
    minus = np.linalg.norm(qa - s * qb, axis=-1)
    plus = np.linalg.norm(qa + s * qb, axis=-1)
    return 4.0 * np.arctan2(minus, plus)


class WeightedDistance(Distance):
    """``‖W·(q1 ⊖ q0)‖`` with rotations weighted by ``rotation_weight`` (m/rad)."""

    kind = "weighted"

    def __init__(self, space: ConfigurationSpace, rotation_weight: float | None = None) -> None:
        super().__init__(space)
        if rotation_weight is None:
            rotation_weight = space.rotation_weight
        _positive("weighted distance", rotation_weight=rotation_weight)
        self.rotation_weight = float(rotation_weight)
        w = self.rotation_weight
        blocks = space.blocks
        self.vector_mask = np.zeros(space.nq, dtype=bool)
        self.vector_weights = np.zeros(space.nq)
        #: weight of each tangent coordinate (1 for translations, w for rotations)
        self.tangent_weights = np.ones(space.nv)
        for b in blocks:
            if b.kind == "vector":
                self.vector_mask[b.iq : b.iq + b.nq] = True
                self.vector_weights[b.iq : b.iq + b.nq] = w if b.rotational else 1.0
            if b.rotational:
                self.tangent_weights[b.iv : b.iv + b.nv] = w
        self._vector_idx = np.flatnonzero(self.vector_mask)
        self._vector_w = self.vector_weights[self._vector_idx]
        self._vector_pairs = list(
            zip(self._vector_idx.tolist(), self._vector_w.tolist(), strict=True)
        )
        self._so3 = [b.iq for b in blocks if b.kind == "so3"]
        self._so2 = [b.iq for b in blocks if b.kind == "so2"]

    def __call__(self, a: np.ndarray, b: np.ndarray) -> float:
        """``d(a → b)`` of two configurations: :meth:`_broadcast`'s formula in scalar
        arithmetic (equal to rounding), since numpy's per-call cost dominates at this size
        and a device loop calls it twice a tick."""
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        if a.shape != (self.space.nq,) or b.shape != (self.space.nq,):
            return super().__call__(a, b)
        x, y = a.tolist(), b.tolist()
        d2 = 0.0
        for i, w in self._vector_pairs:
            d = (y[i] - x[i]) * w
            d2 += d * d
        w2 = self.rotation_weight**2
        for iq in self._so3:
            qa, qb = x[iq : iq + 4], y[iq : iq + 4]
            s = -1.0 if sum(u * v for u, v in zip(qa, qb, strict=True)) < 0.0 else 1.0
            minus = math.sqrt(sum((u - s * v) ** 2 for u, v in zip(qa, qb, strict=True)))
            plus = math.sqrt(sum((u + s * v) ** 2 for u, v in zip(qa, qb, strict=True)))
            theta = 4.0 * math.atan2(minus, plus)
            d2 += w2 * theta * theta
        for iq in self._so2:
            ca, sa, cb, sb = x[iq], x[iq + 1], y[iq], y[iq + 1]
            theta = math.atan2(ca * sb - sa * cb, ca * cb + sa * sb)
            d2 += w2 * theta * theta
        return math.sqrt(d2)

    def norms(self, V: np.ndarray) -> np.ndarray:
        """Weighted norms of tangent vectors (rows of ``V``)."""
        X = np.atleast_2d(V) * self.tangent_weights
        return np.sqrt((X * X).sum(axis=1))  # np.linalg.norm's sum, without its overhead

    def _broadcast(self, A, B):
        idx = self._vector_idx
        diff = (B[..., idx] - A[..., idx]) * self._vector_w
        d2 = (diff * diff).sum(-1)
        w2 = self.rotation_weight**2
        for iq in self._so3:
            theta = _quaternion_angle(A[..., iq : iq + 4], B[..., iq : iq + 4])
            d2 = d2 + w2 * theta * theta
        for iq in self._so2:
            theta = _angle(A[..., iq], A[..., iq + 1], B[..., iq], B[..., iq + 1])
            d2 = d2 + w2 * theta * theta
        return np.sqrt(d2)

    def lower_pairwise(self, A, B):
        """``‖W·Δx‖² + Σ 8w²(1 − |a·b|) + Σ 2w²(1 − cos Δθ) ≤ d²`` (``arccos(x)² ≥ 2(1 − x)``),
        vector parts exact, rotation parts from dot products (matrix products)."""
        A, B = np.atleast_2d(A), np.atleast_2d(B)
        idx = self._vector_idx
        diff = (B[None, :, idx] - A[:, None, idx]) * self._vector_w
        low = (diff * diff).sum(-1)
        w2 = self.rotation_weight**2
        for iq in self._so3:
            low += 8.0 * w2 * (1.0 - np.abs(A[:, iq : iq + 4] @ B[:, iq : iq + 4].T))
        for iq in self._so2:
            low += 2.0 * w2 * (1.0 - A[:, iq : iq + 2] @ B[:, iq : iq + 2].T)
        return np.maximum(low, 0.0)

    def embedding(self, Q, all_signs):
        if len(self._so3) > 1:
            return None  # 2^k sign copies for k quaternions: not worth it
        Q = np.atleast_2d(Q)
        w = self.rotation_weight
        parts = [Q[:, self._vector_idx] * self._vector_w]
        parts += [w * Q[:, iq : iq + 2] for iq in self._so2]
        rows = np.arange(len(Q))
        if not self._so3:
            return np.hstack(parts), rows
        quat = 2.0 * w * Q[:, self._so3[0] : self._so3[0] + 4]
        plus = np.hstack([*parts, quat])
        if not all_signs:
            return plus, rows
        return np.vstack([plus, np.hstack([*parts, -quat])]), np.concatenate([rows, rows])

    def describe(self) -> dict[str, Any]:
        return {"kind": self.kind, "rotation_weight": self.rotation_weight}


class ForwardDistance(Distance):
    """Walking cost of a planar move: forward cheap, backward and sideways penalised.

    Args:
        space: a space whose only joint is a planar root (``[x, y, cos θ, sin θ]``).
        rotation_weight: ``w``, metres per radian (default ``v_f / ω`` = 1.5).
        backward: ``k_b ≥ 1`` (default ``v_f / v_b`` = 3).
        lateral: ``k_l ≥ 1`` (default ``v_f / v_l`` = 5).

    Defaults are those of :meth:`from_speeds` with the gait library's default limits
    (``v_f`` 1.5 m/s, ``v_b`` 0.5 m/s, ``v_l`` 0.3 m/s, ``ω`` 1.0 rad/s).
    """

    kind = "forward"

    def __init__(
        self,
        space: ConfigurationSpace,
        rotation_weight: float = 1.5,
        backward: float = 3.0,
        lateral: float = 5.0,
    ) -> None:
        super().__init__(space)
        space.require_planar_root("the forward distance")
        _positive("forward distance", rotation_weight=rotation_weight, backward=backward)
        _positive("forward distance", lateral=lateral)
        self.rotation_weight = float(rotation_weight)
        self.backward, self.lateral = float(backward), float(lateral)

    @classmethod
    def from_speeds(
        cls,
        space: ConfigurationSpace,
        forward: float = 1.5,
        backward: float = 0.5,
        lateral: float = 0.3,
        angular: float = 1.0,
    ) -> ForwardDistance:
        """Coefficients from a walker's top speeds (m/s, rad/s): ``d / forward`` is a time."""
        _positive("forward distance speeds", forward=forward, backward=backward)
        _positive("forward distance speeds", lateral=lateral, angular=angular)
        return cls(space, forward / angular, forward / backward, forward / lateral)

    @property
    def symmetric(self) -> bool:
        return False

    def _broadcast(self, A, B):
        dx, dy = B[..., 0] - A[..., 0], B[..., 1] - A[..., 1]
        c, s = A[..., 2], A[..., 3]
        f = c * dx + s * dy
        lat = c * dy - s * dx
        theta = _angle(c, s, B[..., 2], B[..., 3])
        back = self.backward * np.minimum(f, 0.0)
        d2 = np.maximum(f, 0.0) ** 2 + back * back + (self.lateral * lat) ** 2
        return np.sqrt(d2 + (self.rotation_weight * theta) ** 2)

    def lower_pairwise(self, A, B):
        A, B = np.atleast_2d(A), np.atleast_2d(B)
        m = min(1.0, self.backward, self.lateral)
        diff = B[None, :, :2] - A[:, None, :2]
        cos = A[:, 2:4] @ B[:, 2:4].T
        low = m * m * (diff * diff).sum(-1) + 2.0 * self.rotation_weight**2 * (1.0 - cos)
        return np.maximum(low, 0.0)

    def embedding(self, Q, all_signs):
        Q = np.atleast_2d(Q)
        m = min(1.0, self.backward, self.lateral)
        return np.hstack([m * Q[:, :2], self.rotation_weight * Q[:, 2:4]]), np.arange(len(Q))

    def describe(self) -> dict[str, Any]:
        return {
            "kind": self.kind,
            "rotation_weight": self.rotation_weight,
            "backward": self.backward,
            "lateral": self.lateral,
        }


def make_distance(space: ConfigurationSpace, spec: dict[str, Any]) -> Distance:
    """A distance from its description (``{"kind": "weighted", "rotation_weight": 0.2}``)."""
    spec = dict(spec)
    kind = spec.pop("kind", "weighted")
    reverse = spec.pop("reversed", False)
    kinds = {"weighted": WeightedDistance, "forward": ForwardDistance}
    if kind == "weighted" and not spec and not reverse:
        return space.metric
    if kind not in kinds:
        raise ProblemError(f"unknown distance {kind!r}; known: {', '.join(kinds)}")
    try:
        distance = kinds[kind](space, **spec)
    except TypeError as exc:
        raise ProblemError(f"distance {kind!r}: {exc}") from exc
    return distance.reversed() if reverse else distance
