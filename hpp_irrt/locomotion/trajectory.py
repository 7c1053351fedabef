"""PATH_TO_TRAJ: time-optimal root trajectories under body-frame gait limits (TOPPRA).

The geometric path is the root curve ``p(s) = (x(s), y(s), θ(s))`` of
:mod:`hpp_irrt.locomotion.root_path` over its own parameter ``s``: the planned path itself,
evaluated by its own ``eval_many`` (the planner's geodesic, θ included),
with validated corner blends. The trajectory is that curve composed with a time law: it
never leaves it. The curve is cut into *sections* where the character must stop (corners
that could not be blended, turns in place); TOPPRA times each section from rest to rest and
the sections follow one another. Along a time law ``s(t)`` with ``ṡ ≥ 0``, the body-frame
controls are

``(v, ω, v_l) = ṡ·g(s)``, ``g = (cos θ·x' + sin θ·y',  θ',  −sin θ·x' + cos θ·y')``

and their time derivatives (what the gait controller sees change)

``d/dt (v, ω, v_l) = g(s)·s̈ + g'(s)·ṡ²``, with
``g' = (cos θ·x'' + sin θ·y'' + θ'·g_l,  θ'',  −sin θ·x'' + cos θ·y'' − θ'·g_v)``.

TOPPRA works with ``u = s̈`` and ``x = ṡ²``; both families are exact TOPPRA constraints,
with no approximation by world-axis boxes:

* speeds, ``−v_back ≤ v ≤ v_fwd``, ``|v_l| ≤ v_lat``, ``|ω| ≤ ω_max`` and the centripetal
  limit ``|v·ω| ≤ a_c``, are bounds on ``x``: ``x ≤ min_k (limit_k/|g_k|)²`` and
  ``x ≤ a_c/|g_v·g_ω|`` (:class:`BodyVelocityConstraint`);
* accelerations ``|d/dt (v, ω, v_l)| ≤ (a_v, a_ω, a_l)`` are canonical linear constraints
  ``a·u + b·x ∈ [−a_max, a_max]`` with ``a = g``, ``b = g'`` (:class:`BodyAccelerationConstraint`).

TOPPRA enforces them at its grid points (every piece of the curve gets its own, its ends
included); limits are scaled by ``TrajectoryOptions.safety`` so that the trajectory between
grid points stays within the nominal limits. The trajectory ends at rest (``ṡ = 0``) and
starts at rest, or — given ``start_speed`` (the interactive planner joining a trajectory
being walked) — at that forward body speed ``v₀``: the first section starts at
``ṡ₀ = v₀ / g_v(0)``, so the body velocity is continuous with the one walked; a start speed
at most ``start_speed_slack`` above what the first grid point allows is lowered to it, a
larger one raises :class:`TrajectoryError` (the character cannot take that path at that
speed: brake first). Between grid points the path acceleration ``s̈`` is constant (TOPPRA's
``ParametrizeConstAccel``).
"""

from __future__ import annotations

import contextlib
import logging
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import toppra
import toppra.algorithm
import toppra.constraint
from toppra.constraint import DiscretizationType
from toppra.constraint.linear_constraint import canlinear_colloc_to_interpolate

from .errors import RootPathError, TrajectoryError
from .root_path import RootCurve, RootPathOptions, build_root_curve, root_space
from .root_pieces import PieceBatch, RootPiece, chunked

if TYPE_CHECKING:  # pragma: no cover
    from ..problem import Problem

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class LocomotionLimits:
    """Body-frame limits of the character's root (defaults: the gait library's range).

    Speeds in m/s and rad/s, accelerations in m/s² and rad/s²; ``centripetal_acceleration``
    bounds ``|v·ω|``."""

    forward_speed: float = 1.5
    backward_speed: float = 0.5
    lateral_speed: float = 0.3
    angular_speed: float = 1.0
    forward_acceleration: float = 0.8
    lateral_acceleration: float = 0.6
    angular_acceleration: float = 1.5
    centripetal_acceleration: float = 1.2

    def scaled(self, factor: float) -> LocomotionLimits:
        return LocomotionLimits(*(factor * getattr(self, f) for f in self.__dataclass_fields__))

    def speed_box(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of ``(v, ω, v_l)``."""
        lo = np.array([-self.backward_speed, -self.angular_speed, -self.lateral_speed])
        hi = np.array([self.forward_speed, self.angular_speed, self.lateral_speed])
        return lo, hi

    def acceleration_box(self) -> np.ndarray:
        """Bounds of ``|d/dt (v, ω, v_l)|``."""
        return np.array(
            [self.forward_acceleration, self.angular_acceleration, self.lateral_acceleration]
        )


@dataclass(frozen=True)
class TrajectoryOptions:
    """TOPPRA settings: ``safety`` scales every limit (grid-point enforcement); grid points
    every ``grid_spacing`` of curve parameter, at least ``piece_gridpoints`` intervals per
    piece and ``min_gridpoints`` per section; ``path``: the root curve's checks and blends."""

    safety: float = 0.97
    grid_spacing: float = 0.02
    piece_gridpoints: int = 12
    min_gridpoints: int = 40
    path: RootPathOptions = field(default_factory=RootPathOptions)
    #: relative excess of a ``start_speed`` over the first grid point's limit that is
    #: lowered to the limit rather than refused (TOPPRA enforces ``safety``-scaled limits)
    start_speed_slack: float = 0.05


def _body_terms(path: toppra.interpolator.AbstractGeometricPath, s: np.ndarray):
    cached = getattr(path, "body_terms", None)
    if cached is not None:
        return cached(s)
    return _evaluate_body_terms(path, s)


def _evaluate_body_terms(path: toppra.interpolator.AbstractGeometricPath, s: np.ndarray):
    q = path(s)
    qs = path(s, 1)
    qss = path(s, 2)
    c, sn = np.cos(q[:, 2]), np.sin(q[:, 2])
    gv = c * qs[:, 0] + sn * qs[:, 1]
    gl = -sn * qs[:, 0] + c * qs[:, 1]
    gw = qs[:, 2]
    g = np.stack([gv, gw, gl], axis=-1)
    dgv = c * qss[:, 0] + sn * qss[:, 1] + gw * gl
    dgl = -sn * qss[:, 0] + c * qss[:, 1] - gw * gv
    dg = np.stack([dgv, qss[:, 2], dgl], axis=-1)
    return g, dg


class BodyVelocityConstraint(toppra.constraint.LinearConstraint):
    """Body-frame speed limits and ``|v·ω| ≤ a_c`` as bounds on ``x = ṡ²``."""

    def __init__(self, limits: LocomotionLimits) -> None:
        super().__init__()
        self.limits = limits
        self.dof = 3
        self._format_string = f"    Body velocity limits: {limits}\n"

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        g, _ = _body_terms(path, np.asarray(gridpoints))
        lim = self.limits
        upper_v = np.where(g[:, 0] >= 0, lim.forward_speed, lim.backward_speed)
        bounds = np.stack(
            [upper_v, np.full(len(g), lim.angular_speed), np.full(len(g), lim.lateral_speed)], -1
        )
        with np.errstate(divide="ignore"):
            xmax = np.min((bounds / np.abs(g)) ** 2, axis=1)
            xmax = np.minimum(xmax, lim.centripetal_acceleration / np.abs(g[:, 0] * g[:, 1]))
        xbound = np.column_stack([np.zeros(len(g)), np.minimum(xmax, 1e8)])
        return None, None, None, None, None, None, xbound


class BodyAccelerationConstraint(toppra.constraint.LinearConstraint):
    """``|g(s)·u + g'(s)·x| ≤ (a_v, a_ω, a_l)``: limits on the controls' rates of change."""

    def __init__(self, limits: LocomotionLimits) -> None:
        super().__init__()
        self.limits = limits
        self.dof = 3
        self.identical = True
        self.discretization_type = DiscretizationType.Interpolation
        self._format_string = f"    Body acceleration limits: {limits}\n"

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        g, dg = _body_terms(path, np.asarray(gridpoints))
        amax = self.limits.acceleration_box()
        f = np.vstack([np.eye(3), -np.eye(3)])
        h = np.concatenate([amax, amax])
        # Enforced at both ends of every grid segment (TOPPRA's "interpolation" scheme).
        return canlinear_colloc_to_interpolate(
            g, dg, np.zeros_like(g), f, h, None, None, np.asarray(gridpoints), identical=True
        )


class SectionPath(toppra.interpolator.AbstractGeometricPath):
    """A section of the root curve as TOPPRA's geometric path: its pieces end to end,
    evaluated per kind in batches (:mod:`hpp_irrt.locomotion.root_pieces`)."""

    def __init__(self, pieces: list[RootPiece]) -> None:
        if not pieces:
            raise ValueError("a section needs at least one piece")
        self.pieces = pieces
        self.offsets = np.concatenate([[0.0], np.cumsum([p.length for p in pieces])])
        kinds: dict[type, list[int]] = {}
        for i, piece in enumerate(pieces):
            kinds.setdefault(type(piece), []).append(i)
        self._group = np.empty(len(pieces), dtype=int)
        self._local = np.empty(len(pieces), dtype=int)
        self._batches: list[PieceBatch] = []
        for g, (kind, ids) in enumerate(kinds.items()):
            self._batches.append(kind.batch_type([pieces[i] for i in ids]))
            self._group[ids] = g
            self._local[ids] = np.arange(len(ids))

        self._terms: tuple[bytes, tuple[np.ndarray, np.ndarray]] | None = None

    def body_terms(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``g(s)`` and ``g'(s)`` (module docstring), kept for the last ``s`` asked: both
        constraints ask for the same grid points."""
        s = np.asarray(s, dtype=float)
        key = s.tobytes()
        if self._terms is None or self._terms[0] != key:
            self._terms = (key, _evaluate_body_terms(self, s))
        return self._terms[1]

    @property
    def length(self) -> float:
        return float(self.offsets[-1])

    @property
    def dof(self) -> int:
        return 3

    @property
    def path_interval(self) -> np.ndarray:
        return np.array([0.0, self.length])

    def _dispatch(self, s, method: str, *args) -> np.ndarray:
        s = np.clip(np.atleast_1d(np.asarray(s, dtype=float)), 0.0, self.length)
        k = np.clip(np.searchsorted(self.offsets, s, side="right") - 1, 0, len(self.pieces) - 1)
        sigma = s - self.offsets[k]
        parts = []
        for g, batch in enumerate(self._batches):
            mask = self._group[k] == g
            if mask.any():
                parts.append(
                    (mask, getattr(batch, method)(self._local[k[mask]], sigma[mask], *args))
                )
        out = np.empty((s.size, *parts[0][1].shape[1:]))
        for mask, values in parts:
            out[mask] = values
        return out

    def __call__(self, path_positions, order: int = 0) -> np.ndarray:
        scalar = np.isscalar(path_positions)
        out = self._dispatch(path_positions, "coordinates", order)
        return out[0] if scalar else out

    def configurations(self, s: np.ndarray) -> np.ndarray:
        return self._dispatch(s, "configurations")

    def path_parameter(self, s: np.ndarray) -> np.ndarray:
        return self._dispatch(s, "path_parameter")

    def gridpoints(self, options: TrajectoryOptions) -> np.ndarray:
        """Grid points: every piece's ends, ``grid_spacing`` apart inside (at least
        ``piece_gridpoints`` intervals per piece), refined to ``min_gridpoints``."""
        per = [
            max(options.piece_gridpoints, int(np.ceil(p.length / options.grid_spacing)))
            for p in self.pieces
        ]
        scale = max(1.0, options.min_gridpoints / sum(per))
        grid = [np.zeros(1)]
        for piece, off, n in zip(self.pieces, self.offsets[:-1], per, strict=True):
            m = int(np.ceil(n * scale))
            grid.append(off + np.linspace(0.0, piece.length, m + 1)[1:])
        return np.concatenate(grid)


class TimeLaw:
    """``s(t)`` through grid points ``s_i`` reached at path speeds ``ṡ_i``, with constant
    ``s̈`` between grid points (TOPPRA's ``ParametrizeConstAccel``)."""

    def __init__(self, s: np.ndarray, sd: np.ndarray) -> None:
        self.s, self.sd = np.asarray(s, dtype=float), np.asarray(sd, dtype=float)
        ds = np.diff(self.s)
        mean = self.sd[:-1] + self.sd[1:]
        if np.any(mean <= 0):
            i = int(np.flatnonzero(mean <= 0)[0])
            raise TrajectoryError(
                f"TOPPRA stopped the root inside the path (at s = {self.s[i]:.3f}): no motion"
            )
        self.t = np.concatenate([[0.0], np.cumsum(2.0 * ds / mean)])
        self.sdd = (self.sd[1:] ** 2 - self.sd[:-1] ** 2) / (2.0 * ds)

    @property
    def duration(self) -> float:
        return float(self.t[-1])

    def __call__(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(s, ṡ, s̈)`` at times ``t`` (clipped to the law's interval)."""
        t = np.clip(t, 0.0, self.duration)
        i = np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, len(self.sdd) - 1)
        dt = t - self.t[i]
        u = self.sdd[i]
        sd = np.maximum(self.sd[i] + u * dt, 0.0)
        s = np.clip(self.s[i] + self.sd[i] * dt + 0.5 * u * dt * dt, self.s[0], self.s[-1])
        return s, sd, u


@dataclass(frozen=True)
class TimedSection:
    """A section of the root curve and its time law, starting at time ``start``."""

    path: SectionPath
    law: TimeLaw
    start: float

    @property
    def duration(self) -> float:
        return self.law.duration

    def evaluate(self, t: np.ndarray, order: int) -> np.ndarray:
        s, sd, sdd = self.law(t)
        if order == 0:
            return self.path(s)
        if order == 1:
            return self.path(s, 1) * sd[:, None]
        if order == 2:
            return self.path(s, 2) * (sd**2)[:, None] + self.path(s, 1) * sdd[:, None]
        raise ValueError(f"order {order} is not supported")


@dataclass(frozen=True)
class _SplineSection:
    """Timed poses interpolated by a clamped cubic spline in time (no geometric path)."""

    spline: toppra.SplineInterpolator
    duration: float
    start: float = 0.0

    def evaluate(self, t: np.ndarray, order: int) -> np.ndarray:
        return np.asarray(self.spline(t, order)).reshape(np.size(t), 3)


class RootTrajectory:
    """A timed root motion ``t ↦ (x, y, θ)`` (θ unwrapped) ending at rest (and starting at
    rest unless made with a ``start_speed``).

    ``__call__(t, order)`` evaluates the pose (order 0) or its time derivatives;
    :meth:`controls` gives ``(v, ω, v_l)`` in the body frame and :meth:`control_rates` their
    time derivatives. Made by :func:`path_to_trajectory`, it is the root curve composed with
    TOPPRA's time laws: :meth:`configurations` gives the root configurations in the planned
    path's space and :meth:`path_parameter` the planned path's parameter at each time.
    """

    def __init__(
        self,
        sections: list[TimedSection] | list[_SplineSection],
        curve: RootCurve | None = None,
        waypoints: np.ndarray | None = None,
    ) -> None:
        self.sections = sections
        self.curve = curve
        self._starts = np.array([s.start for s in sections])
        self.duration = float(sections[-1].start + sections[-1].duration)
        #: The geometric path ``(x, y, θ)`` the trajectory follows, densely (for drawing).
        self.waypoints = waypoints
        self.compute_time = 0.0

    @classmethod
    def from_samples(cls, times: np.ndarray, poses: np.ndarray) -> RootTrajectory:
        """A trajectory through timed poses ``(x, y, θ)`` (cubic spline in time, clamped so it
        starts and ends at rest). No limit is enforced: the controller clamps controls
        beyond the gait library's range and warns."""
        times = np.asarray(times, dtype=float)
        poses = np.asarray(poses, dtype=float)
        if times.ndim != 1 or poses.shape != (times.size, 3) or times.size < 2:
            raise RootPathError(
                "timed root poses must be (N,) times and (N, 3) poses with N ≥ 2; "
                f"got {times.shape}, {poses.shape}"
            )
        if not (np.isfinite(times).all() and np.isfinite(poses).all()):
            raise RootPathError("timed root poses contain NaN or infinite values")
        if np.any(np.diff(times) <= 0):
            raise RootPathError("times of a timed root trajectory must increase strictly")
        spline = toppra.SplineInterpolator(times - times[0], poses, bc_type="clamped")
        return cls([_SplineSection(spline, float(times[-1] - times[0]))], waypoints=poses)

    def _locate(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        t = np.clip(np.atleast_1d(np.asarray(t, dtype=float)), 0.0, self.duration)
        k = np.clip(np.searchsorted(self._starts, t, side="right") - 1, 0, len(self.sections) - 1)
        return t, k

    def __call__(self, t: np.ndarray | float, order: int = 0) -> np.ndarray:
        t, k = self._locate(t)
        out = np.empty((t.size, 3))
        for i in np.unique(k):
            mask = k == i
            section = self.sections[i]
            out[mask] = section.evaluate(t[mask] - section.start, order)
        return out

    def _on_curve(self, t: np.ndarray | float, method: str) -> np.ndarray:
        if self.curve is None:
            raise ValueError("this trajectory was made from timed samples: it has no root curve")
        t, k = self._locate(t)
        parts = {}
        for i in np.unique(k):
            mask = k == i
            section = self.sections[i]
            s = section.law(t[mask] - section.start)[0]
            parts[i] = (mask, getattr(section.path, method)(s))
        first = next(iter(parts.values()))[1]
        out = np.empty((t.size, *first.shape[1:]))
        for mask, values in parts.values():
            out[mask] = values
        return out

    def configurations(self, t: np.ndarray | float) -> np.ndarray:
        """Root configurations at times ``t`` in the planned path's space: ``(n, nq)``."""
        if self.curve is None:
            space = root_space("planar", 1.0)
            xyt = self(t)
            neutral = np.repeat(space.neutral()[None], len(xyt), 0)
            return chunked(space.integrates, neutral, xyt)
        return self._on_curve(t, "configurations")

    def path_parameter(self, t: np.ndarray | float) -> np.ndarray:
        """The planned path's parameter that the root stands for at times ``t`` (on a blend:
        the parameter it replaces, linearly; on a turn in place: the corner's)."""
        return self._on_curve(t, "path_parameter")

    def controls(self, t: np.ndarray | float) -> np.ndarray:
        """Body-frame ``(v, ω, v_l)`` at times ``t``: ``(n, 3)``."""
        q, dq = self(t), self(t, 1)
        c, s = np.cos(q[:, 2]), np.sin(q[:, 2])
        return np.stack(
            [c * dq[:, 0] + s * dq[:, 1], dq[:, 2], -s * dq[:, 0] + c * dq[:, 1]], axis=-1
        )

    def control_rates(self, t: np.ndarray | float) -> np.ndarray:
        """``d/dt (v, ω, v_l)`` at times ``t``: ``(n, 3)``."""
        q, dq, ddq = self(t), self(t, 1), self(t, 2)
        c, s = np.cos(q[:, 2]), np.sin(q[:, 2])
        v = c * dq[:, 0] + s * dq[:, 1]
        vl = -s * dq[:, 0] + c * dq[:, 1]
        w = dq[:, 2]
        return np.stack(
            [
                c * ddq[:, 0] + s * ddq[:, 1] + w * vl,
                ddq[:, 2],
                -s * ddq[:, 0] + c * ddq[:, 1] - w * v,
            ],
            axis=-1,
        )


def start_path_speed(path: SectionPath, speed: float) -> float:
    """``ṡ₀ = v₀ / g_v(0)``: the path speed at which a section starts at forward body speed
    ``speed`` (m/s); :class:`TrajectoryError` if the section does not start forward."""
    if speed <= 0.0:
        return 0.0
    g, _ = _evaluate_body_terms(path, np.zeros(1))
    forward = float(g[0, 0])
    if forward <= 1e-9 or abs(g[0, 2]) > 1e-3 * max(forward, 1e-9):
        raise TrajectoryError(
            f"the root path does not start forward along the heading (body-frame tangent "
            f"{np.round(g[0], 4).tolist()}): it cannot start at {speed:.3f} m/s"
        )
    return speed / forward


@contextlib.contextmanager
def _quiet_toppra():
    """TOPPRA's own warnings off for one call: it logs each retry of a numerically hard
    forward pass (dozens per interactive session); the failures that matter come back as
    a :class:`TrajectoryError`, which the callers handle or report."""
    logger = logging.getLogger("toppra")
    level = logger.level
    logger.setLevel(max(level, logging.ERROR))
    try:
        yield
    finally:
        logger.setLevel(level)


def _time_section(
    path: SectionPath,
    limits: LocomotionLimits,
    options: TrajectoryOptions,
    start_speed: float = 0.0,
) -> TimeLaw:
    grid = path.gridpoints(options)
    scaled = limits.scaled(options.safety)
    velocity = BodyVelocityConstraint(scaled)
    instance = toppra.algorithm.TOPPRA(
        [velocity, BodyAccelerationConstraint(scaled)],
        path,
        gridpoints=grid,
        solver_wrapper="seidel",
    )
    sd0 = start_path_speed(path, start_speed)
    if sd0 > 0.0:
        xmax = float(velocity.compute_constraint_params(path, grid)[-1][0, 1])
        top = np.sqrt(xmax)
        if sd0 > top * (1.0 + options.start_speed_slack):
            raise TrajectoryError(
                f"the root path cannot start at {start_speed:.3f} m/s: its first point allows "
                f"{start_speed * top / sd0:.3f} m/s under {scaled}"
            )
        sd0 = min(sd0, (1.0 - 1e-3) * top)  # TOPPRA's forward pass fails at the very edge
    with _quiet_toppra():
        _, sd, _ = instance.compute_parameterization(sd0, 0.0)
    if sd is None or not np.isfinite(sd).all():
        start = f" from {start_speed:.3f} m/s" if sd0 > 0 else ""
        raise TrajectoryError(
            f"TOPPRA found no time parametrisation{start} of a {path.length:.2f} m section of "
            f"the root path under {limits}"
        )
    return TimeLaw(grid, np.maximum(np.asarray(sd, dtype=float), 0.0))


def path_to_trajectory(
    path: object,
    limits: LocomotionLimits | None = None,
    options: TrajectoryOptions | None = None,
    root_joint: str | None = None,
    problem: Problem | None = None,
    start_speed: float = 0.0,
) -> RootTrajectory:
    """PATH_TO_TRAJ: the time-optimal trajectory along a root path under body-frame limits.

    ``path`` is a planner's ``Path``, anything with ``.waypoints``, ``(N, 4)`` planar
    configurations, ``(N, 3)`` ``(x, y, θ)`` or ``(N, 2)`` positions (see
    :mod:`hpp_irrt.locomotion.root_path`). With ``problem``, corner blends are checked
    against its scene and arrays are joined by its space's geodesics. ``start_speed``
    (m/s, forward): the speed the trajectory starts at (default at rest; see the module
    docstring). Raises :class:`RootPathError` on a bad path and :class:`TrajectoryError`
    when TOPPRA finds no parametrisation.
    """
    if not (np.isfinite(start_speed) and start_speed >= 0.0):
        raise TrajectoryError(f"start_speed must be a finite speed >= 0 m/s, got {start_speed}")
    limits = limits if limits is not None else LocomotionLimits()
    options = options if options is not None else TrajectoryOptions()
    start = time.perf_counter()
    curve = build_root_curve(path, root_joint=root_joint, problem=problem, options=options.path)
    sections: list[TimedSection] = []
    t0 = 0.0
    for k, pieces in enumerate(curve.sections):
        section = SectionPath(pieces)
        law = _time_section(section, limits, options, start_speed if k == 0 else 0.0)
        sections.append(TimedSection(section, law, t0))
        t0 += law.duration
    step = options.path.resolution
    drawn = []
    for section in sections:
        n = int(np.ceil(section.path.length / step)) + 1
        drawn.append(section.path(np.linspace(0.0, section.path.length, n)))
    traj = RootTrajectory(sections, curve, np.concatenate(drawn))
    traj.compute_time = time.perf_counter() - start
    log.info(
        "PATH_TO_TRAJ: %.2f of path, %d section(s), %d blend(s) -> %.2f s of motion (%.1f ms)",
        sum(s.path.length for s in sections),
        len(sections),
        curve.blends,
        traj.duration,
        1e3 * traj.compute_time,
    )
    return traj
