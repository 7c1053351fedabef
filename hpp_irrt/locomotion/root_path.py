"""Planar root paths of the character: input checks and SE(2) helpers.

A root configuration is a Pinocchio planar-joint configuration ``[x, y, cos θ, sin θ]``
(nq 4, nv 3, tangent ``(v_x, v_y, ω)`` in the body frame). Paths arrive as a
:class:`hpp_irrt.steering.Path` (anything with ``.waypoints``), an ``(N, 4)`` array of planar
configurations, an ``(N, 3)`` array of ``(x, y, θ)`` or, for a ``translation2d`` root, an
``(N, 2)`` array of positions whose heading is derived from the walking direction.

All SE(2) arithmetic goes through Pinocchio's planar Lie group (``pin.integrate``,
``pin.interpolate``, ``pin.difference``). The only conversion to coordinates is
``θ = atan2(sin θ, cos θ)`` unwrapped along the path, which TOPPRA uses as the geometric
path ``(x, y, θ)``.

Checks (:class:`RootPathError`): fewer than two waypoints, NaN/inf, ``(cos, sin)`` pairs off
the unit circle, a jump, zero total length. A planner's path may legitimately have long
straight segments (after shortcutting), so a *jump* is a step that stands out: longer
(in ``ds = sqrt(dx² + dy² + (r·dθ)²)``) than ``jump_ratio`` times the median step of the
path and than ``min_jump`` metres, or longer than ``max_step`` metres, or a rotation of
``max_turn`` (π) or more between two waypoints (its direction is ambiguous).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .errors import RootPathError

log = logging.getLogger(__name__)

_PLANAR = pin.Model()
_PLANAR.addJoint(0, pin.JointModelPlanar(), pin.SE3.Identity(), "root")


def planar_model() -> pin.Model:
    """A Pinocchio model with a single planar joint (nq 4, nv 3)."""
    return _PLANAR


def to_planar(xytheta: np.ndarray) -> np.ndarray:
    """``(N, 3)`` ``(x, y, θ)`` -> ``(N, 4)`` planar configurations."""
    a = np.asarray(xytheta, dtype=float).reshape(-1, 3)
    return np.stack([a[:, 0], a[:, 1], np.cos(a[:, 2]), np.sin(a[:, 2])], axis=-1)


def from_planar(q: np.ndarray) -> np.ndarray:
    """``(N, 4)`` planar configurations -> ``(N, 3)`` ``(x, y, θ)`` with θ unwrapped."""
    q = np.asarray(q, dtype=float).reshape(-1, 4)
    theta = np.unwrap(np.arctan2(q[:, 3], q[:, 2]))
    return np.stack([q[:, 0], q[:, 1], theta], axis=-1)


def integrate_twist(start: np.ndarray, twist: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Body poses ``(x, y, θ)`` at ``times`` under a constant body-frame twist
    ``(v, v_l, ω)`` from ``start`` ``(x, y, θ)``: ``q(t) = integrate(q0, ξ·t)`` on SE(2),
    θ kept continuous (``θ0 + ω·t``)."""
    q0 = to_planar(start)[0]
    xi = np.asarray(twist, dtype=float)
    times = np.asarray(times, dtype=float)
    qs = np.array([pin.integrate(_PLANAR, q0, xi * t) for t in times])
    return np.column_stack([qs[:, 0], qs[:, 1], float(np.asarray(start)[2]) + xi[2] * times])


@dataclass(frozen=True)
class RootPathOptions:
    """Checks and resampling of root paths.

    * ``jump_ratio``, ``min_jump`` (m), ``max_step`` (m), ``max_turn`` (rad): a step between
      consecutive waypoints is a jump when it is longer than ``jump_ratio`` × the median step
      and ``min_jump``, or longer than ``max_step``, or turns by ``max_turn`` or more.
    * ``resolution`` (m): spacing of the densified path (SE(2) geodesic interpolation between
      waypoints) handed to TOPPRA.
    * ``rotation_radius`` (m): weight of rotations in the path length,
      ``ds² = dx² + dy² + (r·dθ)²``.
    * ``smoothing`` (m): standard deviation, in path length, of the Gaussian that smooths the
      densified path (waypoints joined by geodesics have piecewise-constant curvature, whose
      jumps would be acceleration spikes); it moves the path by ``≈ κσ²/2`` on curves of
      curvature ``κ`` and cuts sharp corners by ``≈ 0.4σ``. 0 disables it.
    """

    jump_ratio: float = 25.0
    min_jump: float = 0.5
    max_step: float = 50.0
    max_turn: float = np.pi
    resolution: float = 0.05
    rotation_radius: float = 0.5
    smoothing: float = 0.08


def _waypoints(path: object) -> np.ndarray:
    wp = getattr(path, "waypoints", path)
    try:
        arr = np.asarray(wp, dtype=float)
    except (TypeError, ValueError) as exc:
        raise RootPathError(f"root path is not an array of configurations: {exc}") from exc
    return arr


def heading_from_translation(xy: np.ndarray) -> np.ndarray:
    """θ along a 2-D path: the direction of the path tangent (walking forward), unwrapped.

    A segment without motion takes the heading of the next moving one (the last moving one
    at the end); a waypoint takes the mean heading of its two segments."""
    d = np.diff(xy, axis=0)
    moving = np.linalg.norm(d, axis=1) > 1e-9
    if not moving.any():
        raise RootPathError("translation2d root path has zero length")
    idx = np.where(moving)[0]
    nxt = np.minimum(np.searchsorted(idx, np.arange(d.shape[0])), idx.size - 1)
    seg = np.unwrap(np.arctan2(d[idx[nxt], 1], d[idx[nxt], 0]))
    theta = np.empty(xy.shape[0])
    theta[0], theta[-1] = seg[0], seg[-1]
    theta[1:-1] = 0.5 * (seg[:-1] + seg[1:])
    return theta


def root_path_xytheta(
    path: object, root_joint: str | None = None, options: RootPathOptions | None = None
) -> np.ndarray:
    """Validated ``(N, 3)`` ``(x, y, θ)`` waypoints (θ unwrapped) of any accepted input."""
    options = options if options is not None else RootPathOptions()
    if root_joint is not None and root_joint not in ("planar", "translation2d"):
        raise RootPathError(
            f"cannot animate a path with a {root_joint!r} root joint: the character walks on "
            "the floor, the root must be 'planar' (x, y, θ) or 'translation2d' (x, y)"
        )
    arr = _waypoints(path)
    if arr.ndim != 2:
        raise RootPathError(f"root path must be a 2-D array (N, nq), got shape {arr.shape}")
    n, nq = arr.shape
    if root_joint == "planar" and nq != 4:
        raise RootPathError(f"planar root path must have nq 4, got {nq}")
    if root_joint == "translation2d" and nq != 2:
        raise RootPathError(f"translation2d root path must have nq 2, got {nq}")
    if nq not in (2, 3, 4):
        raise RootPathError(
            f"root path configurations have {nq} coordinates: expected 4 (planar [x, y, cos θ, "
            "sin θ]), 3 (x, y, θ) or 2 (translation2d); 7 is a free flyer, not a walking root"
        )
    if n < 2:
        raise RootPathError(f"root path has {n} configuration(s): at least 2 are needed")
    bad = ~np.isfinite(arr).all(axis=1)
    if bad.any():
        raise RootPathError(
            f"root path has NaN or infinite values at waypoint(s) {np.where(bad)[0][:10].tolist()}"
        )
    if nq == 4:
        norm = np.hypot(arr[:, 2], arr[:, 3])
        off = np.abs(norm - 1.0) > 1e-3
        if off.any():
            i = int(np.where(off)[0][0])
            raise RootPathError(
                f"planar configuration {i} has (cos θ, sin θ) = {arr[i, 2:].tolist()} "
                "off the unit circle"
            )
        xyt = from_planar(arr)
        steps = np.array([pin.difference(_PLANAR, arr[i], arr[i + 1]) for i in range(n - 1)])
        dtheta = steps[:, 2]
        xyt[:, 2] = xyt[0, 2] + np.concatenate([[0.0], np.cumsum(dtheta)])
    elif nq == 3:
        xyt = arr.copy()
    else:
        xyt = np.column_stack([arr, heading_from_translation(arr)])
        log.info("translation2d root path: heading taken from the walking direction")
    d = np.diff(xyt, axis=0)
    trans = np.linalg.norm(d[:, :2], axis=1)
    rot = np.abs(d[:, 2])
    step = np.hypot(trans, options.rotation_radius * rot)
    limit = min(
        options.max_step, max(options.min_jump, options.jump_ratio * float(np.median(step)))
    )
    jump = (step > limit) | (rot >= options.max_turn - 1e-9)
    if jump.any():
        i = int(np.where(jump)[0][0])
        raise RootPathError(
            f"root path jumps between waypoints {i} and {i + 1}: {trans[i]:.3f} m and "
            f"{rot[i]:.3f} rad (a step above {limit:.3f} m, {options.jump_ratio:g}x the median "
            f"step, or a turn of π or more; see RootPathOptions)"
        )
    if float(np.sum(step)) < 1e-6:
        raise RootPathError("root path has zero length: all configurations are equal")
    return xyt


def densify(xyt: np.ndarray, options: RootPathOptions | None = None) -> np.ndarray:
    """Waypoints ``(x, y, θ)`` resampled every ``options.resolution`` (path-length metric) along
    the SE(2) geodesics between consecutive waypoints (``pin.interpolate`` on the planar
    joint), θ kept unwrapped."""
    options = options if options is not None else RootPathOptions()
    q = to_planar(xyt)
    out = [xyt[:1]]
    for i in range(xyt.shape[0] - 1):
        d = xyt[i + 1] - xyt[i]
        length = float(np.hypot(np.hypot(d[0], d[1]), options.rotation_radius * d[2]))
        if length < 1e-9:
            continue
        k = max(1, int(np.ceil(length / options.resolution)))
        s = np.arange(1, k + 1) / k
        seg = np.array([pin.interpolate(_PLANAR, q[i], q[i + 1], float(u)) for u in s])
        sx = from_planar(seg)
        sx[:, 2] = xyt[i, 2] + d[2] * s  # geodesic rotation is linear in u; keep θ unwrapped
        out.append(sx)
    return np.concatenate(out, axis=0)


def smooth(dense: np.ndarray, sigma: float, resolution: float) -> np.ndarray:
    """Gaussian smoothing of densified waypoints ``(x, y, θ)`` along the path (standard
    deviation ``sigma`` m, samples ``resolution`` m apart). The ends are padded by point
    reflection, which keeps them in place and leaves straight lines unchanged."""
    if sigma <= 0 or dense.shape[0] < 3:
        return dense
    h = max(1, int(round(sigma / resolution)))
    k = np.arange(-3 * h, 3 * h + 1)
    kernel = np.exp(-0.5 * (k / h) ** 2)
    kernel /= kernel.sum()
    pad = min(3 * h, dense.shape[0] - 1)
    head = 2 * dense[0] - dense[pad:0:-1]
    tail = 2 * dense[-1] - dense[-2 : -pad - 2 : -1]
    ext = np.concatenate([head, dense, tail], axis=0)
    if pad < 3 * h:
        ext = np.concatenate(
            [np.repeat(ext[:1], 3 * h - pad, 0), ext, np.repeat(ext[-1:], 3 * h - pad, 0)], 0
        )
    out = np.stack([np.convolve(ext[:, j], kernel, mode="valid") for j in range(3)], axis=-1)
    out[0], out[-1] = dense[0], dense[-1]
    return out
