"""Cubic Bézier local paths for a walking character's root (paper §4.1, after Pettré [20]).

Between oriented planar configurations ``(p0, θ0)`` and ``(p1, θ1)`` the curve is

``c(u) = Σ_i B_i³(u)·P_i``, ``P0 = p0``, ``P1 = p0 + d·a·h(θ0)``, ``P2 = p1 − d·a·h(θ1)``,
``P3 = p1``, ``u ∈ [0, 1]``,

with ``h(θ) = (cos θ, sin θ)``, ``a = handle·‖p1 − p0‖`` and ``d = +1`` (walking forward) or
``−1`` (backward). The heading along the curve is the tangent direction, ``θ(u) =
atan2(d·ċ(u))``, so the character always faces (or backs along) where it goes and the end
headings are exactly ``θ0`` and ``θ1``. A pair is joined when the curve's curvature stays
within ``max_curvature`` (sampled on a fine grid) and its speed ``‖ċ‖`` never vanishes;
otherwise :meth:`BezierSteering.steer` refuses it. Forward is preferred: the backward curve
is used only where it is valid and shorter once its length is multiplied by
``backward_cost``.

Parameter and length (m)
    ``t = u·L`` with ``L = ∫₀¹ √((k·‖ċ‖)² + (w·θ̇)²) du`` (Gauss–Legendre), ``k = 1`` forward
    and ``backward_cost`` backward, ``w`` the natural metric's rotation weight: the natural
    metric's arc length, with backward walking made dearer.

Point-speed bound (certification)
    Robot points move at most ``(max ‖ċ‖ + r·max |θ̇|)/L`` per unit of ``t``, ``r`` the
    robot's horizontal radius. ``max ‖ċ‖ ≤ 3·max_i ‖P_{i+1} − P_i‖`` (convex hull of the
    hodograph), and ``|θ̇| = |ċ × c̈| / ‖ċ‖² ≤ max |ċ × c̈| / min ‖ċ‖²`` with both extrema
    exact (critical points of a cubic and a quartic polynomial in ``u``).

Default curvature bound: ``1.33 m⁻¹`` (0.75 m radius) — the gait library's top turning rate
``ω = 1 rad/s`` while walking at half its top speed (``1.5/2 m/s``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ProblemError
from ..spaces.configuration_space import ConfigurationSpace
from .base import SteeringMethod
from .local_path import LocalPaths

_GAUSS_U, _GAUSS_W = np.polynomial.legendre.leggauss(16)
_GAUSS_U, _GAUSS_W = 0.5 * (_GAUSS_U + 1.0), 0.5 * _GAUSS_W
#: grid on which the curvature bound is checked
_CURVATURE_GRID = np.linspace(0.0, 1.0, 257)


@dataclass(frozen=True)
class BezierOptions:
    """Options of :class:`BezierSteering`.

    Attributes:
        max_curvature: largest curvature of a curve (1/m: per unit of the problem's length).
        handle: handle length as a fraction of the chord ``‖p1 − p0‖``.
        backward: whether backward curves (``d = −1``) may be used.
        backward_cost: length factor of backward walking (≥ 1; default ``v_f/v_b`` = 3).
        free_sample_heading: trees extend toward a sample's *position*, arriving along the
            chord (a walker heads for a place, not a pose), rather than toward its sampled
            heading; joins (to the goal, between trees, shortcuts) stay exact.
    """

    max_curvature: float = 1.0 / 0.75
    handle: float = 1.0 / 3.0
    backward: bool = True
    backward_cost: float = 3.0
    free_sample_heading: bool = True

    def __post_init__(self) -> None:
        if not (np.isfinite(self.max_curvature) and self.max_curvature > 0):
            raise ProblemError(f"bezier: max_curvature must be > 0, got {self.max_curvature}")
        if not (np.isfinite(self.handle) and 0 < self.handle < 1):
            raise ProblemError(f"bezier: handle must be in (0, 1), got {self.handle}")
        if not (np.isfinite(self.backward_cost) and self.backward_cost >= 1):
            raise ProblemError(f"bezier: backward_cost must be >= 1, got {self.backward_cost}")


def _bernstein(P: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Points of cubic curves: ``P`` (M, 4, 2), ``u`` (M,) or (M, G) → (M, 2) or (M, G, 2)."""
    u = u[..., None]
    v = 1.0 - u
    P = P if u.ndim == 2 else P[:, None]
    return (
        v**3 * P[..., 0, :] + 3 * u * v * v * P[..., 1, :] + 3 * u * u * v * P[..., 2, :]
    ) + u**3 * P[..., 3, :]


def _hodograph(P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Power-basis coefficients of ``ċ(u) = A + B·u + C·u²`` and ``c̈ = B + 2C·u``."""
    D = 3.0 * np.diff(P, axis=1)  # (K, 3, 2) Bézier coefficients of ċ
    A = D[:, 0]
    B = 2.0 * (D[:, 1] - D[:, 0])
    C = D[:, 0] - 2.0 * D[:, 1] + D[:, 2]
    return A, np.stack([B, C], axis=1)


def _velocity(P: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``ċ`` and ``c̈`` at ``u`` (same broadcasting as :func:`_bernstein`)."""
    A, BC = _hodograph(P)
    B, C = BC[:, 0], BC[:, 1]
    if u.ndim == 2:
        A, B, C = A[:, None], B[:, None], C[:, None]
    u = u[..., None]
    return A + B * u + C * u * u, B + 2.0 * C * u


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _extrema_on_unit(coeffs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Exact min and max over ``u ∈ [0, 1]`` of polynomials ``Σ coeffs[:, i]·u^i`` (K, n)."""
    K, n = coeffs.shape
    candidates = [np.zeros((K, 1)), np.ones((K, 1))]
    deriv = coeffs[:, 1:] * np.arange(1, n)  # (K, n - 1), degree n - 2
    degree = n - 2
    if degree >= 1:
        lead = deriv[:, -1]
        safe = np.abs(lead) > 1e-300
        companion = np.zeros((K, degree, degree))
        companion[:, 1:, :-1] = np.eye(degree - 1) if degree > 1 else 0.0
        companion[:, :, -1] = -deriv[:, :-1] / np.where(safe, lead, 1.0)[:, None]
        roots = np.linalg.eigvals(companion)
        real = np.where(np.abs(roots.imag) < 1e-9, roots.real, 0.0)
        real = np.where(safe[:, None], np.clip(real, 0.0, 1.0), 0.0)
        candidates.append(real)
        if not safe.all():  # lower-degree derivative: dense fallback for those rows
            candidates.append(np.where(safe[:, None], 0.0, np.linspace(0, 1, 65)[None, :]))
    U = np.concatenate(candidates, axis=1)
    values = np.sum(coeffs[:, None, :] * U[..., None] ** np.arange(n), axis=-1)
    return values.min(axis=1), values.max(axis=1)


class BezierPaths(LocalPaths):
    """Cubic Bézier local paths of a planar root, and turns in place (see the module
    docstring).

    Args:
        space: a planar-root configuration space.
        P: control points, shape (K, 4, 2).
        direction: ``+1`` forward, ``−1`` backward, ``0`` a turn in place, shape (K,).
        options: the steering options (backward cost).
        turn: for turns in place, ``(θ0, Δθ)`` per path, shape (K, 2) (ignored elsewhere).
    """

    kind = "bezier"
    #: stored parameters: ``(P1x, P1y, P2x, P2y, d)``, or ``(θ0, Δθ, 0, 0, 0)`` for a turn
    n_params = 5

    def __init__(
        self,
        space: ConfigurationSpace,
        P: np.ndarray,
        direction: np.ndarray,
        options: BezierOptions,
        turn: np.ndarray | None = None,
    ) -> None:
        self.P = np.asarray(P, dtype=float).reshape(-1, 4, 2)
        self.direction = np.asarray(direction, dtype=float).reshape(-1)
        self.turn = np.zeros((len(self.P), 2)) if turn is None else np.asarray(turn, float)
        self.turn = self.turn.reshape(-1, 2)
        self.options = options
        self.space = space
        self.turning = self.direction == 0
        Q0 = self._configurations(np.zeros(len(self.P)))
        Q1 = self._configurations(np.ones(len(self.P)))
        super().__init__(space, Q0, Q1, self._lengths())

    # -- geometry ---------------------------------------------------------------------------
    def _configurations(self, u: np.ndarray, idx: np.ndarray | None = None) -> np.ndarray:
        idx = np.arange(len(self.P)) if idx is None else idx
        P, d = self.P[idx], self.direction[idx]
        xy = _bernstein(P, u)
        vel, _ = _velocity(P, u)
        heading = d[:, None] * vel
        norm = np.linalg.norm(heading, axis=-1, keepdims=True)
        heading = np.where(norm > 1e-300, heading / np.where(norm > 1e-300, norm, 1.0), [1.0, 0.0])
        turning = self.turning[idx]
        if turning.any():
            theta = self.turn[idx, 0] + u * self.turn[idx, 1]
            spin = np.stack([np.cos(theta), np.sin(theta)], axis=-1)
            heading[turning] = spin[turning]
            xy[turning] = P[turning, 0]
        return np.concatenate([xy, heading], axis=-1)

    def _weights(self) -> np.ndarray:
        return np.where(self.direction >= 0, 1.0, self.options.backward_cost)

    def _lengths(self) -> np.ndarray:
        u = np.broadcast_to(_GAUSS_U, (len(self.P), len(_GAUSS_U)))
        vel, acc = _velocity(self.P, u)
        speed2 = (vel * vel).sum(-1)
        speed = np.sqrt(speed2)
        turn = np.abs(_cross(vel, acc)) / np.where(speed2 > 1e-300, speed2, np.inf)
        w = self.space.rotation_weight
        k = self._weights()[:, None]
        length = np.sqrt((k * speed) ** 2 + (w * turn) ** 2) @ _GAUSS_W
        return np.where(self.turning, w * np.abs(self.turn[:, 1]), length)

    def curvature(self, u: np.ndarray) -> np.ndarray:
        """Signed curvature of each curve at parameters ``u`` (K, G) (1/m; 0 for turns)."""
        vel, acc = _velocity(self.P, u)
        speed = np.linalg.norm(vel, axis=-1)
        kappa = _cross(vel, acc) / np.where(speed > 1e-300, speed, np.inf) ** 3
        return np.where(self.turning[:, None], 0.0, kappa)

    def min_speed(self) -> np.ndarray:
        """``min_u ‖ċ(u)‖`` (exact), per curve (0 for turns)."""
        A, BC = _hodograph(self.P)
        B, C = BC[:, 0], BC[:, 1]
        # ‖A + Bu + Cu²‖² = a0 + a1 u + a2 u² + a3 u³ + a4 u⁴
        coeffs = np.stack(
            [
                (A * A).sum(-1),
                2 * (A * B).sum(-1),
                (B * B).sum(-1) + 2 * (A * C).sum(-1),
                2 * (B * C).sum(-1),
                (C * C).sum(-1),
            ],
            axis=1,
        )
        low, _ = _extrema_on_unit(coeffs)
        return np.sqrt(np.maximum(low, 0.0))

    def max_turn(self) -> np.ndarray:
        """``max_u |ċ × c̈|`` (exact), per curve (m²)."""
        A, BC = _hodograph(self.P)
        B, C = BC[:, 0], BC[:, 1]
        # (A + Bu + Cu²) × (B + 2Cu) = A×B + 2(A×C)u + (B×C)u²  (C×C = 0, B×B = 0)
        coeffs = np.stack([_cross(A, B), 2 * _cross(A, C), _cross(B, C)], axis=1)
        low, high = _extrema_on_unit(coeffs)
        return np.maximum(np.abs(low), np.abs(high))

    # -- LocalPaths ----------------------------------------------------------------------
    @property
    def params(self) -> np.ndarray:
        inner = np.concatenate([self.P[:, 1], self.P[:, 2]], axis=1)
        inner[self.turning] = np.c_[self.turn[self.turning], np.zeros((self.turning.sum(), 2))]
        return np.concatenate([inner, self.direction[:, None]], axis=1)

    def eval(self, edge, t):
        edge = np.asarray(edge, dtype=np.int64)
        return self._configurations(self._fraction(edge, t), edge)

    def derivative(self, edge, t):
        edge = np.asarray(edge, dtype=np.int64)
        u = self._fraction(edge, t)
        vel, acc = _velocity(self.P[edge], u)
        speed2 = (vel * vel).sum(-1)
        spin = _cross(vel, acc) / np.where(speed2 > 1e-300, speed2, np.inf)
        turning = self.turning[edge]
        vel[turning], spin[turning] = 0.0, self.turn[edge[turning], 1]
        length = self.length[edge]
        scale = np.where(length > 0, 1.0 / np.where(length > 0, length, 1.0), 0.0)
        return np.concatenate([vel, spin[:, None]], axis=1) * scale[:, None]

    def speed_bound(self):
        arm = float(self.space.lever_arms[2])
        hull = 3.0 * np.linalg.norm(np.diff(self.P, axis=1), axis=-1).max(axis=1)
        low = self.min_speed()
        spin = self.max_turn() / np.where(low > 1e-12, low, np.nan) ** 2
        spin = np.where(self.turning, np.abs(self.turn[:, 1]), spin)
        hull = np.where(self.turning, 0.0, hull)
        bound = (hull + arm * spin) / np.where(self.length > 0, self.length, np.inf)
        return np.where(self.length > 0, np.nan_to_num(bound, nan=np.inf), 0.0)

    def extract(self, t0, t1):
        k = np.arange(len(self))
        u0 = self._fraction(k, np.broadcast_to(t0, k.shape))
        u1 = self._fraction(k, np.broadcast_to(t1, k.shape))
        flip = u0 > u1
        lo, hi = np.minimum(u0, u1), np.maximum(u0, u1)
        P = _subdivide(self.P, lo, hi)
        P[flip] = P[flip, ::-1]
        d = np.where(flip, -self.direction, self.direction)
        turn = np.c_[self.turn[:, 0] + u0 * self.turn[:, 1], (u1 - u0) * self.turn[:, 1]]
        return BezierPaths(self.space, P, d, self.options, turn)

    def take(self, idx):
        return BezierPaths(
            self.space, self.P[idx], self.direction[idx], self.options, self.turn[idx]
        )

    def reversed(self):
        turn = np.c_[self.turn[:, 0] + self.turn[:, 1], -self.turn[:, 1]]
        return BezierPaths(self.space, self.P[:, ::-1], -self.direction, self.options, turn)

    @classmethod
    def concatenate(cls, parts):
        return BezierPaths(
            parts[0].space,
            np.concatenate([p.P for p in parts]),
            np.concatenate([p.direction for p in parts]),
            parts[0].options,
            np.concatenate([p.turn for p in parts]),
        )


def _subdivide(P: np.ndarray, u0: np.ndarray, u1: np.ndarray) -> np.ndarray:
    """Control points of each curve restricted to ``[u0, u1]`` (blossoming)."""

    def blossom(a, b, c):
        # polar form of the cubic at (a, b, c): de Casteljau with a different u per level
        Q = P
        for u in (a, b, c):
            u = u[:, None, None]
            Q = Q[:, :-1] * (1 - u) + Q[:, 1:] * u
        return Q[:, 0]

    return np.stack(
        [blossom(u0, u0, u0), blossom(u0, u0, u1), blossom(u0, u1, u1), blossom(u1, u1, u1)],
        axis=1,
    )


class BezierSteering(SteeringMethod):
    """Joins planar-root configurations by curvature-bounded cubic Bézier curves.

    Args:
        space: a configuration space whose only joint is a planar root.
        options: curvature bound, handles, backward walking.
    """

    kind = "bezier"
    n_params = BezierPaths.n_params

    def __init__(self, space: ConfigurationSpace, options: BezierOptions | None = None) -> None:
        space.require_planar_root("Bézier steering (use steering 'straight' otherwise)")
        super().__init__(space)
        self.options = options or BezierOptions()
        self.free_headings = self.options.free_sample_heading

    def _curves(self, Q0: np.ndarray, Q1: np.ndarray, d: float) -> BezierPaths:
        p0, p1 = Q0[:, :2], Q1[:, :2]
        a = self.options.handle * np.linalg.norm(p1 - p0, axis=1, keepdims=True)
        P = np.stack([p0, p0 + d * a * Q0[:, 2:4], p1 - d * a * Q1[:, 2:4], p1], axis=1)
        return BezierPaths(self.space, P, np.full(len(Q0), d), self.options)

    def feasible(self, paths: BezierPaths, Q0: np.ndarray, Q1: np.ndarray) -> np.ndarray:
        """Curves within the curvature bound whose speed never vanishes (two configurations
        at the same place cannot be joined: the heading follows the tangent)."""
        chord = np.linalg.norm(Q1[:, :2] - Q0[:, :2], axis=1)
        grid = np.broadcast_to(_CURVATURE_GRID, (len(paths), _CURVATURE_GRID.size))
        with np.errstate(invalid="ignore"):
            bend = np.abs(paths.curvature(grid)).max(axis=1)
        moving = paths.min_speed() > 1e-6 * np.maximum(chord, 1e-12)
        return (chord >= 1e-12) & moving & (bend <= self.options.max_curvature)

    def why_not(self, q0: np.ndarray, q1: np.ndarray) -> str:
        chord = float(np.linalg.norm(q1[:2] - q0[:2]))
        if chord < 1e-12:
            return "they are at the same place (a turn in place joins equal positions only)"
        bends = []
        for d in (1.0, -1.0) if self.options.backward else (1.0,):
            curve = self._curves(q0[None, :], q1[None, :], d)
            bends.append(float(np.abs(curve.curvature(_CURVATURE_GRID[None, :])).max()))
        return (
            f"the curve would bend with curvature {min(bends):.3g} (1/length unit) over "
            f"{chord:.3g} of chord, beyond max_curvature {self.options.max_curvature:.3g}"
        )

    def turns(self, Q0: np.ndarray, heading: np.ndarray) -> BezierPaths:
        """Turns in place from ``Q0`` to the unit ``heading`` vectors (the shorter way)."""
        theta0 = np.arctan2(Q0[:, 3], Q0[:, 2])
        delta = np.arctan2(
            Q0[:, 2] * heading[:, 1] - Q0[:, 3] * heading[:, 0],
            Q0[:, 2] * heading[:, 0] + Q0[:, 3] * heading[:, 1],
        )
        P = np.repeat(Q0[:, None, :2], 4, axis=1)
        return BezierPaths(self.space, P, np.zeros(len(Q0)), self.options, np.c_[theta0, delta])

    def steer(self, Q0, Q1):
        Q0, Q1 = np.atleast_2d(Q0), np.atleast_2d(Q1)
        forward = self._curves(Q0, Q1, 1.0)
        ok = self.feasible(forward, Q0, Q1)
        P, d, turn = forward.P, forward.direction, forward.turn.copy()
        if self.options.backward:
            backward = self._curves(Q0, Q1, -1.0)
            ok_back = self.feasible(backward, Q0, Q1)
            use_back = ok_back & (~ok | (backward.length < forward.length))
            P = np.where(use_back[:, None, None], backward.P, P)
            d = np.where(use_back, -1.0, d)
            ok = ok | ok_back
        # the same place, another heading: a turn in place
        same = np.linalg.norm(Q1[:, :2] - Q0[:, :2], axis=1) < 1e-12
        if same.any():
            spin = self.turns(Q0[same], Q1[same, 2:4])
            P[same], d[same], turn[same] = spin.P, 0.0, spin.turn
            ok[same] = True
        return BezierPaths(self.space, P, d, self.options, turn), ok

    def _free_heading(self, Q0, Q1, free_end: bool):
        """Local paths heading for ``Q1`` (``free_end``) or leaving ``Q0`` (not ``free_end``).

        Exact curves where feasible; elsewhere the free end's heading is replaced by the
        chord direction (forward) or its opposite (backward), whichever is feasible and
        shorter — a walker heading for a point rather than for a pose. Heading for a point
        *behind* (more than 90° off the current heading), or one too close aside for any
        curve within the bound, starts by turning in place to face it, as a person turns
        around rather than walking a loop (``toward`` only).
        """
        if self.options.free_sample_heading:  # the sample's heading is not wanted
            paths = self._curves(Q0, Q1, 1.0)
            ok, exact = np.zeros(len(Q0), dtype=bool), np.zeros(len(Q0), dtype=bool)
        else:
            paths, ok = self.steer(Q0, Q1)
            exact = ok.copy()
        chord = Q1[:, :2] - Q0[:, :2]
        norm = np.linalg.norm(chord, axis=1, keepdims=True)
        heading = chord / np.where(norm > 0, norm, 1.0)
        behind = (np.einsum("ij,ij->i", Q0[:, 2:4], heading) < 0) & (norm[:, 0] > 0)
        retry = np.flatnonzero(~ok & ~(behind & free_end))
        P, d, turn = paths.P.copy(), paths.direction.copy(), paths.turn.copy()
        if retry.size:
            best_P = np.zeros((retry.size, 4, 2))
            best_d, best_len = np.zeros(retry.size), np.full(retry.size, np.inf)
            for sign in (1.0, -1.0) if self.options.backward else (1.0,):
                A, B = Q0[retry].copy(), Q1[retry].copy()
                (B if free_end else A)[:, 2:4] = sign * heading[retry]
                candidate, good = self.steer(A, B)
                better = good & (candidate.length < best_len)
                best_P[better], best_d[better] = candidate.P[better], candidate.direction[better]
                best_len[better] = candidate.length[better]
            best_ok = np.isfinite(best_len)
            use = retry[best_ok]
            P[use], d[use], turn[use] = best_P[best_ok], best_d[best_ok], 0.0
            ok[use] = True
        spin = np.flatnonzero(~ok | behind) if free_end else np.zeros(0, int)
        spin = spin[norm[spin, 0] > 0]
        if spin.size:
            turns = self.turns(Q0[spin], heading[spin])
            P[spin], d[spin], turn[spin] = turns.P, 0.0, turns.turn
            ok[spin] = True
        return BezierPaths(self.space, P, d, self.options, turn), ok, exact

    def toward(self, Q0, Q1):
        return self._free_heading(np.atleast_2d(Q0), np.atleast_2d(Q1), free_end=True)

    def away(self, Q0, Q1):
        return self._free_heading(np.atleast_2d(Q0), np.atleast_2d(Q1), free_end=False)

    def paths(self, Q0, Q1, params):
        Q0, Q1, params = np.atleast_2d(Q0), np.atleast_2d(Q1), np.atleast_2d(params)
        P = np.stack([Q0[:, :2], params[:, 0:2], params[:, 2:4], Q1[:, :2]], axis=1)
        turning = params[:, 4] == 0
        P[turning] = Q0[turning, None, :2]
        turn = np.where(turning[:, None], params[:, 0:2], 0.0)
        return BezierPaths(self.space, P, params[:, 4], self.options, turn)

    def describe(self) -> dict[str, Any]:
        return {
            "kind": self.kind,
            "max_curvature": self.options.max_curvature,
            "handle": self.options.handle,
            "backward": self.options.backward,
            "backward_cost": self.options.backward_cost,
            "free_sample_heading": self.options.free_sample_heading,
        }
