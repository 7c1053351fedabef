"""PATH_TO_TRAJ: time-optimal root trajectories under body-frame gait limits (TOPPRA).

The geometric path is ``p(s) = (x(s), y(s), θ(s))``, a cubic spline through the densified
root path parametrised by its length ``ds² = dx² + dy² + (r·dθ)²`` (m). Along a time law
``s(t)`` with ``ṡ ≥ 0``, the body-frame controls are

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

TOPPRA enforces them at its grid points; limits are scaled by ``TrajectoryOptions.safety``
so that the trajectory between grid points stays within the nominal limits. The
trajectory starts and ends at rest (``ṡ = 0``).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

import numpy as np
import toppra
import toppra.algorithm
import toppra.constraint
from toppra.constraint import DiscretizationType
from toppra.constraint.linear_constraint import canlinear_colloc_to_interpolate

from .errors import RootPathError, TrajectoryError
from .root_path import RootPathOptions, densify, root_path_xytheta, smooth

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
    """TOPPRA settings: ``safety`` scales every limit (grid-point enforcement), grid points
    every ``grid_spacing`` metres of path length (at least ``min_gridpoints``), and the root
    path checks/resampling."""

    safety: float = 0.97
    grid_spacing: float = 0.02
    min_gridpoints: int = 100
    path: RootPathOptions = field(default_factory=RootPathOptions)


def _body_terms(path: toppra.interpolator.AbstractGeometricPath, s: np.ndarray):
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


class RootTrajectory:
    """A timed root motion ``t ↦ (x, y, θ)`` (θ unwrapped) starting and ending at rest.

    ``__call__(t, order)`` evaluates the pose (order 0) or its time derivatives;
    :meth:`controls` gives ``(v, ω, v_l)`` in the body frame and :meth:`control_rates` their
    time derivatives.
    """

    def __init__(self, timed, duration: float, waypoints: np.ndarray | None = None) -> None:
        self._timed = timed
        self.duration = float(duration)
        #: The densified geometric path ``(x, y, θ)`` the trajectory follows.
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
        return cls(spline, times[-1] - times[0], poses)

    def __call__(self, t: np.ndarray | float, order: int = 0) -> np.ndarray:
        t = np.clip(np.atleast_1d(np.asarray(t, dtype=float)), 0.0, self.duration)
        return np.asarray(self._timed(t, order)).reshape(t.size, 3)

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


def path_length_parameter(xyt: np.ndarray, rotation_radius: float) -> np.ndarray:
    """Cumulative path length ``s`` of waypoints ``(x, y, θ)`` (m)."""
    d = np.diff(xyt, axis=0)
    ds = np.sqrt(d[:, 0] ** 2 + d[:, 1] ** 2 + (rotation_radius * d[:, 2]) ** 2)
    return np.concatenate([[0.0], np.cumsum(ds)])


def path_to_trajectory(
    path: object,
    limits: LocomotionLimits | None = None,
    options: TrajectoryOptions | None = None,
    root_joint: str | None = None,
) -> RootTrajectory:
    """PATH_TO_TRAJ: the time-optimal trajectory along a root path under body-frame limits.

    ``path`` is anything :func:`hpp_irrt.locomotion.root_path.root_path_xytheta` accepts
    (a ``Path`` with ``.waypoints``, ``(N, 4)`` planar configurations, ``(N, 3)``
    ``(x, y, θ)``). Raises :class:`RootPathError` on a bad path and
    :class:`TrajectoryError` when TOPPRA finds no parametrisation.
    """
    limits = limits if limits is not None else LocomotionLimits()
    options = options if options is not None else TrajectoryOptions()
    start = time.perf_counter()
    xyt = root_path_xytheta(path, root_joint=root_joint, options=options.path)
    dense = smooth(densify(xyt, options.path), options.path.smoothing, options.path.resolution)
    s = path_length_parameter(dense, options.path.rotation_radius)
    keep = np.concatenate([[True], np.diff(s) > 1e-9])
    dense, s = dense[keep], s[keep]
    if dense.shape[0] < 2:
        raise RootPathError("root path has zero length")
    spline = toppra.SplineInterpolator(s, dense)
    n_grid = max(options.min_gridpoints, int(np.ceil(s[-1] / options.grid_spacing)) + 1)
    grid = np.linspace(0.0, s[-1], n_grid)
    scaled = limits.scaled(options.safety)
    instance = toppra.algorithm.TOPPRA(
        [BodyVelocityConstraint(scaled), BodyAccelerationConstraint(scaled)],
        spline,
        gridpoints=grid,
        parametrizer="ParametrizeConstAccel",
        solver_wrapper="seidel",
    )
    timed = instance.compute_trajectory(0.0, 0.0)
    if timed is None:
        raise TrajectoryError(
            f"TOPPRA found no time parametrisation of the root path ({s[-1]:.2f} m) under {limits}"
        )
    traj = RootTrajectory(timed, timed.duration, dense)
    traj.compute_time = time.perf_counter() - start
    log.info(
        "PATH_TO_TRAJ: %.2f m of path -> %.2f s of motion (%d grid points, %.1f ms)",
        s[-1],
        traj.duration,
        n_grid,
        1e3 * traj.compute_time,
    )
    return traj
