"""The root curve the character walks: the planned root path, exactly, with validated corner
blends.

Inputs
    A root configuration is a Pinocchio planar-joint configuration ``[x, y, cos θ, sin θ]``
    (nq 4) or, for a ``translation2d`` root, a position ``[x, y]`` (nq 2). A root path is a
    planner's :class:`hpp_irrt.steering.Path` (used through ``space``, ``length``, ``eval_many``,
    ``derivative``, ``waypoints`` and the waypoints' parameters ``cumulative``), anything with
    ``.waypoints``, or an array: ``(N, 4)`` planar configurations, ``(N, 3)`` ``(x, y, θ)``,
    ``(N, 2)`` positions. Arrays (and objects with waypoints only) are joined by the straight
    geodesics of the problem's space when a problem is given, else of an R² × SO(2) space of
    rotation weight ``RootPathOptions.rotation_radius``.

Coordinates
    The curve is ``p(σ) = (x, y, θ)`` with θ unwrapped (continuous), over its own parameter σ
    (the path's parameter on the parts that follow the path). Coordinates come from the
    space's Lie-group ``difference`` between configurations a short way apart (R² × SO(2):
    ``(Δx, Δy, Δθ)``), so θ is never read off a ``(cos, sin)`` pair; configurations of blends
    come from ``integrate``.

Pieces (:mod:`hpp_irrt.locomotion.root_pieces`)
    * :class:`PathSpan` — a part ``[a, b]`` of the path with a continuous tangent: ``p(σ)``
      is the path at ``a + σ``, evaluated with the path's own ``eval_many`` (the planner's
      geodesic), θ included; corners are found with its ``derivative`` on both sides of
      each waypoint. For a ``translation2d`` root the heading is the direction of the
      tangent (the cylinder is symmetric).
    * :class:`CornerBlend` — at a corner (the tangent jumps), the part ``[s_k − r, s_k + r]``
      is replaced by the quintic Hermite curve matching position, first and second
      derivatives of the path at both ends (so curvature is continuous). It is kept only if
      it deviates from the planned heading by at most ``max_heading_deviation`` (compared at
      the same path parameter; the radius is scaled down until it does) and, given a
      problem, passes :func:`sample_collisions`; a colliding blend's radius is halved, and
      after ``attempts`` halvings the character stops at the corner instead.
    * :class:`TurnInPlace` — at a corner of a ``translation2d`` path: stop, turn by the short
      way to the next direction, go on.

    Pieces joined with a continuous tangent form a *section*; the character stops between
    sections (unblended corners, turns in place) and at both ends.

Free space
    :func:`sample_collisions` is the one check of the walked curve against the scene
    (certified: samples at most ``check_step`` of robot-point displacement apart, margin
    ``check_step/2``). :func:`check_root_path` refuses a root path that fails it, naming the
    first colliding waypoint (or the two waypoints around the first colliding sample), its
    configuration and the colliding pair.

Checks (:class:`RootPathError`): fewer than two waypoints, NaN/inf, ``(cos, sin)`` pairs off
the unit circle, zero total length, a root path whose space is not a walking root, and — for
an array given without a problem, which nothing else checks — a jump. Paths may legitimately
have long straight segments (after shortcutting), so a *jump* is a step that stands out:
longer (in ``ds = sqrt(dx² + dy² + (r·dθ)²)``) than ``jump_ratio`` times the median step of
the path and than ``min_jump`` metres, or longer than ``max_step`` metres, or a rotation of
``max_turn`` (π) or more between two waypoints (its direction is ambiguous).
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ..model import make_root_joint
from ..spaces.configuration_space import ConfigurationSpace
from ..steering.path import Path
from ..validation.collision import CollisionChecker
from .errors import RootPathError
from .root_pieces import (
    BlendBatch,
    CornerBlend,
    PathSpan,
    PieceBatch,
    RootPiece,
    SpanBatch,
    TurnInPlace,
    chunked,
)

if TYPE_CHECKING:  # pragma: no cover
    from ..problem import Problem

log = logging.getLogger(__name__)

_PLANAR = pin.Model()
_PLANAR.addJoint(0, pin.JointModelPlanar(), pin.SE3.Identity(), "root")

#: Bounds of the spaces built for root paths given as arrays (the bounds play no role).
_FAR = 1e6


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
class BlendOptions:
    """Corner blends (see the module docstring).

    * ``enabled``: blend corners at all (else stop at every corner).
    * ``radius`` (path parameter units, m): largest part of the path replaced on each side
      of a corner; also at most half of each adjacent span.
    * ``max_heading_deviation`` (rad): largest difference between the blend's heading and
      the planned heading at the same path parameter (0.5°).
    * ``check_step`` (m): largest displacement of any point of the robot between two
      checked samples of a blend (see :func:`first_collision`).
    * ``attempts``: halvings of the radius of a colliding blend before stopping at the
      corner instead.
    * ``min_speed_ratio``: a blend whose speed drops below this fraction of the path's (a
      corner that nearly reverses the motion) is not used.
    """

    enabled: bool = True
    radius: float = 0.5
    max_heading_deviation: float = float(np.radians(0.5))
    check_step: float = 0.002
    attempts: int = 4
    min_speed_ratio: float = 0.2


@dataclass(frozen=True)
class RootPathOptions:
    """Checks, pieces and sampling of root paths.

    * ``jump_ratio``, ``min_jump`` (m), ``max_step`` (m), ``max_turn`` (rad): a step between
      consecutive waypoints is a jump when it is longer than ``jump_ratio`` × the median step
      and ``min_jump``, or longer than ``max_step``, or turns by ``max_turn`` or more.
    * ``rotation_radius`` (m per rad): weight of rotations in the metric of root paths given
      as arrays without a problem, and the parameter length of a turn in place per radian.
    * ``resolution`` (path parameter units): spacing of the drawn root path
      (:attr:`RootTrajectory.waypoints`).
    * ``blend``: :class:`BlendOptions`.
    """

    jump_ratio: float = 25.0
    min_jump: float = 0.5
    max_step: float = 50.0
    max_turn: float = np.pi
    rotation_radius: float = 0.5
    resolution: float = 0.05
    blend: BlendOptions = field(default_factory=BlendOptions)


# -- input checks ---------------------------------------------------------------------------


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
    path: object,
    root_joint: str | None = None,
    options: RootPathOptions | None = None,
    check_jumps: bool = True,
) -> np.ndarray:
    """Validated ``(N, 3)`` ``(x, y, θ)`` waypoints (θ unwrapped) of any accepted input;
    ``check_jumps=False`` skips the jump heuristic (for paths that are continuous by
    construction or checked against a scene)."""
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
        xyt[:, 2] = xyt[0, 2] + np.concatenate([[0.0], np.cumsum(steps[:, 2])])
    elif nq == 3:
        xyt = arr.copy()
    else:
        xyt = np.column_stack([arr, heading_from_translation(arr)])
    d = np.diff(xyt, axis=0)
    trans = np.linalg.norm(d[:, :2], axis=1)
    rot = np.abs(d[:, 2]) if nq != 2 else np.zeros(n - 1)
    step = np.hypot(trans, options.rotation_radius * rot)
    limit = min(
        options.max_step, max(options.min_jump, options.jump_ratio * float(np.median(step)))
    )
    jump = (step > limit) | (rot >= options.max_turn - 1e-9)
    if check_jumps and jump.any():
        i = int(np.where(jump)[0][0])
        raise RootPathError(
            f"root path jumps between waypoints {i} and {i + 1}: {trans[i]:.3f} m and "
            f"{rot[i]:.3f} rad (a step above {limit:.3f} m, {options.jump_ratio:g}x the median "
            f"step, or a turn of π or more; see RootPathOptions)"
        )
    if float(np.sum(step)) < 1e-6:
        raise RootPathError("root path has zero length: all configurations are equal")
    return xyt


def root_space(root_joint: str, rotation_weight: float) -> ConfigurationSpace:
    """The configuration space of a lone walking root (for root paths given as arrays)."""
    model = pin.Model()
    model.addJoint(0, make_root_joint(root_joint), pin.SE3.Identity(), "root")
    lower = np.full(model.nq, -_FAR)
    return ConfigurationSpace(model, lower, -lower, rotation_weight)


def _is_path(obj: object) -> bool:
    names = ("space", "length", "eval_many", "derivative", "cumulative")
    return all(hasattr(obj, a) for a in names)


def as_root_path(
    path: object,
    root_joint: str | None = None,
    problem: Problem | None = None,
    options: RootPathOptions | None = None,
) -> tuple[object, float | None]:
    """The planner-style path to follow, and the initial heading to keep (arrays given as
    ``(x, y, θ)`` keep their θ unwrapped as given), after the input checks."""
    options = options if options is not None else RootPathOptions()
    space = getattr(problem, "space", None)
    if root_joint is None and problem is not None:
        root_joint = getattr(problem, "root_joint", None)
    # A planner's path is continuous by construction, and with a problem the free-space
    # check refuses what a jump would hide: the jump heuristic is for bare arrays only.
    bare = not _is_path(path) and problem is None
    xyt = root_path_xytheta(path, root_joint=root_joint, options=options, check_jumps=bare)
    if _is_path(path):
        nq = path.space.nq
        if space is not None and space.nq != nq:
            raise RootPathError(
                f"root path has nq {nq} but the problem's space has nq {space.nq}: not its path"
            )
        if nq not in (2, 4):
            raise RootPathError(f"root path space has nq {nq}: not a walking root (nq 4 or 2)")
        return path, None
    arr = _waypoints(path)
    nq = arr.shape[1]
    kind = "translation2d" if nq == 2 else "planar"
    if space is None:
        space = root_space(kind, options.rotation_radius)
    elif space.nq != (2 if kind == "translation2d" else 4):
        raise RootPathError(
            f"root path has {nq} coordinates per waypoint but the problem's space has nq {space.nq}"
        )
    if nq == 3:
        waypoints = chunked(space.integrates, np.repeat(space.neutral()[None], len(xyt), 0), xyt)
        return Path(space, waypoints), float(xyt[0, 2])
    return Path(space, arr), None


# -- free space -----------------------------------------------------------------------------


def sample_collisions(problem: Problem, configurations: np.ndarray, step: float) -> np.ndarray:
    """Which samples of a curve fail the quick certificate (boolean per row).

    Samples are at most ``step`` of robot-point displacement apart
    (:func:`point_displacements`), so each pose between two samples is within ``step/2`` of
    one of them: samples that pass with a security margin of ``step/2`` (1 mm at the default
    2 mm) certify the whole curve collision free. A flagged sample is not necessarily in
    collision — it may only be closer than ``step/2``: :func:`first_collision` refines
    around it. One batched call.
    """
    checker = CollisionChecker(
        problem.space, problem.geometry_model, 0.5 * step, problem.checker.n_threads
    )
    return checker.collisions(np.atleast_2d(configurations))


#: levels of refinement around a sample closer than the margin, and the factor by which the
#: sampling step shrinks at each (2 mm → 0.25 mm → 31 µm → 4 µm → 0.5 µm)
REFINE_LEVELS = 4
REFINE_FACTOR = 8


@dataclass(frozen=True)
class SampledCurve:
    """A curve that :func:`first_collision` can re-sample more densely: its configurations
    and its ``(x, y, θ)`` / ``(x, y)`` coordinates at parameters ``u`` (any increasing
    parameter: time, arc length), and the robot's radius about its root (for
    :func:`point_displacements`)."""

    configurations: Callable[[np.ndarray], np.ndarray]
    coordinates: Callable[[np.ndarray], np.ndarray]
    radius: float


def first_collision(
    problem: Problem,
    configurations: np.ndarray,
    step: float,
    curve: SampledCurve | None = None,
    params: np.ndarray | None = None,
) -> int | None:
    """Index of the first sample of a curve near which the curve is not certified collision
    free (margin-free), or ``None``.

    ``configurations`` sample the curve at most ``step`` of robot-point displacement apart
    (at parameters ``params`` of ``curve``). Samples that pass with margin ``step/2``
    certify their neighbourhood; a flagged sample in collision without a margin is a
    collision. Otherwise (closer than ``step/2``, not touching), given the ``curve``, the
    part between its two neighbours is sampled ``REFINE_FACTOR`` times more densely and
    certified the same way, down ``REFINE_LEVELS`` levels (below that it counts as a
    contact: conservative); without the curve a flagged sample counts as a collision. A
    curve the planner's continuous validation certified may pass within a fraction of a
    millimetre of an obstacle: the refinement accepts it without shrinking the free space.
    """
    Q = np.atleast_2d(configurations)
    threads = problem.checker.n_threads
    checker = CollisionChecker(problem.space, problem.geometry_model, 0.0, threads)
    if curve is None or params is None:
        flagged = np.flatnonzero(checker.collisions(Q, margin=0.5 * step))
        return int(flagged[0]) if flagged.size else None
    u = np.asarray(params, dtype=float)
    return _first_uncertified(checker, Q, u, step, curve, REFINE_LEVELS)


def _first_uncertified(
    checker: CollisionChecker,
    Q: np.ndarray,
    u: np.ndarray,
    step: float,
    curve: SampledCurve,
    levels: int,
) -> int | None:
    flagged = np.flatnonzero(checker.collisions(Q, margin=0.5 * step))
    if flagged.size == 0:
        return None
    touching = flagged[checker.collisions(Q[flagged], margin=0.0)]
    for i in flagged:
        if touching.size and i >= touching[0]:
            return int(touching[0])
        if levels == 0:
            return int(i)
        lo, hi = u[max(i - 1, 0)], u[min(i + 1, len(u) - 1)]
        fine = step / REFINE_FACTOR
        sigma, _ = samples_by_displacement(
            lambda s, lo=lo: curve.coordinates(lo + s), hi - lo, fine, curve.radius
        )
        sub = lo + sigma
        if (
            _first_uncertified(checker, curve.configurations(sub), sub, fine, curve, levels - 1)
            is not None
        ):
            return int(i)
    return None


def collision_detail(problem: Problem, q: np.ndarray, step: float) -> str:
    """What makes ``q`` fail :func:`first_collision`: the colliding pairs or the clearance."""
    checker = CollisionChecker(problem.space, problem.geometry_model, 0.0, 1)
    pairs = checker.colliding_pairs(q)
    if pairs:
        return "; ".join(f"{a} collides with {b}" for a, b in pairs[:3])
    c = checker.clearance(q)
    return (
        f"{c.robot_geometry} is {c.distance * 1000:.3f} mm from {c.obstacle_geometry}: too "
        f"close to certify the curve near it (checked down to "
        f"{0.5 * step / REFINE_FACTOR**REFINE_LEVELS * 1e6:.1f} µm)"
    )


def point_displacements(coords: np.ndarray, radius: float) -> np.ndarray:
    """Bound on the displacement of any robot point between consecutive root poses
    ``(x, y, θ)`` (or ``(x, y)``): ``|Δp| + radius·|Δθ|``, ``radius`` the robot's horizontal
    radius about its root."""
    d = np.diff(coords, axis=0)
    out = np.linalg.norm(d[:, :2], axis=1)
    if coords.shape[1] > 2:
        out = out + radius * np.abs(d[:, 2])
    return out


def robot_radius(problem: Problem) -> float:
    """Horizontal radius (m) of the problem's robot about its root joint."""
    return float(getattr(problem, "radius", 0.0))


# -- sampling -------------------------------------------------------------------------------


def samples_by_displacement(
    coordinates, length: float, step: float, radius: float
) -> tuple[np.ndarray, np.ndarray]:
    """Parameters ``σ ∈ [0, length]`` of a curve ``coordinates(σ) -> (n, 3 | 2)`` whose poses
    are at most ``step`` of robot-point displacement apart (:func:`point_displacements`),
    and the poses there."""
    n = max(2, int(np.ceil(length / max(step, 1e-9))) + 1)
    for _ in range(6):
        sigma = np.linspace(0.0, length, n)
        coords = coordinates(sigma)
        worst = float(point_displacements(coords, radius).max(initial=0.0))
        if worst <= step:
            break
        n = int(np.ceil(n * 1.1 * worst / step)) + 1
    return sigma, coords


def batch_samples(batch: PieceBatch, step: float, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Rows (piece indices) and parameters sampling every piece of ``batch`` at most ``step``
    of robot-point displacement apart, ends included, piece after piece."""
    lengths = batch.lengths
    counts = np.maximum(2, np.ceil(lengths / max(step, 1e-9)).astype(int) + 1)
    done: dict[int, np.ndarray] = {}
    todo = np.arange(len(lengths))
    for _ in range(6):
        rows = np.repeat(todo, counts[todo])
        start = np.repeat(np.cumsum(counts[todo]) - counts[todo], counts[todo])
        local = np.arange(rows.size) - start
        sigma = local / (counts[rows] - 1) * lengths[rows]
        coords = batch.coordinates(rows, sigma)
        disp = np.append(point_displacements(coords, radius), 0.0)
        disp[np.flatnonzero(local == counts[rows] - 1)] = 0.0  # across two pieces
        worst = np.maximum.reduceat(disp, np.cumsum(counts[todo]) - counts[todo])
        for j, piece in enumerate(todo):
            if worst[j] <= step:
                done[int(piece)] = sigma[rows == piece]
        todo = todo[worst > step]
        if todo.size == 0:
            break
        counts[todo] = np.ceil(counts[todo] * 1.1 * worst[worst > step] / step).astype(int) + 1
    for piece in todo:  # a piece that did not converge keeps its densest sampling
        done[int(piece)] = np.linspace(0.0, lengths[piece], counts[piece])
    order = sorted(done)
    rows = np.concatenate([np.full(done[k].size, k) for k in order])
    return rows, np.concatenate([done[k] for k in order])


# -- the curve ------------------------------------------------------------------------------


@dataclass
class RootCurve:
    """The root curve: sections of pieces (the character stops between sections)."""

    path: object
    sections: list[list[RootPiece]]
    #: corners blended, corners where the character stops (incl. turns in place), and
    #: blends refused because they collided at every radius tried
    blends: int = 0
    stops: int = 0
    refused_blends: int = 0

    @property
    def space(self) -> ConfigurationSpace:
        return self.path.space

    @property
    def pieces(self) -> list[RootPiece]:
        return [p for section in self.sections for p in section]


def _raw_tangent(path: object, s: float, before: bool) -> np.ndarray:
    """``path.derivative`` just before or just after parameter ``s``."""
    eps = 1e-9 * max(1.0, abs(s))
    return np.asarray(path.derivative(s - eps if before else s + eps), dtype=float)


def _is_corner(a: np.ndarray, b: np.ndarray, translation: bool) -> bool:
    if translation:
        a, b = a[:2], b[:2]
    scale = max(float(np.linalg.norm(a)), float(np.linalg.norm(b)), 1e-12)
    return float(np.linalg.norm(a / scale - b / scale)) > 1e-4


def _spans(path: object, theta0: float | None) -> list[PathSpan]:
    """The path cut at its corners into spans with a continuous tangent, θ chained across
    them (for a ``translation2d`` root, a span starts with its own tangent's heading)."""
    knots = _distinct_knots(path)[0]
    translation = path.space.nq == 2
    cuts = [knots[0]]
    for s in knots[1:-1]:
        if _is_corner(_raw_tangent(path, s, True), _raw_tangent(path, s, False), translation):
            cuts.append(s)
    cuts.append(knots[-1])
    return PathSpan.spans(path, np.array(cuts), theta0)


def _distinct_knots(path: object) -> tuple[np.ndarray, np.ndarray]:
    """The waypoints' parameters without repeats, and the waypoint index of each."""
    knots = np.asarray(path.cumulative, dtype=float)
    keep = np.flatnonzero(np.concatenate([[True], np.diff(knots) > 1e-9]))
    if knots[-1] - knots[0] <= 1e-9:
        raise RootPathError("root path has zero length: all configurations are equal")
    return knots[keep], keep


def _blend_corners(
    spans: list[PathSpan], options: BlendOptions, problem: Problem | None
) -> tuple[list[CornerBlend | None], np.ndarray]:
    """A blend (or ``None``) at each corner between consecutive spans, and whether each
    corner's blends were refused for colliding. All corners are processed together, round
    after round: the heading bound rescales a blend's radius, a collision halves it."""
    n = len(spans) - 1
    blends: list[CornerBlend | None] = [None] * max(n, 0)
    refused = np.zeros(max(n, 0), dtype=bool)
    if n <= 0 or not options.enabled:
        return blends, refused
    batch = SpanBatch(spans)
    space, lengths = spans[0].space, batch.lengths
    r = np.minimum(options.radius, 0.5 * np.minimum(lengths[:-1], lengths[1:]))
    tries = np.zeros(n, dtype=int)
    active = np.flatnonzero(r > 1e-6)
    u = np.linspace(0.0, 1.0, 65)
    for _ in range(options.attempts + 4):
        if active.size == 0:
            break
        ra, inc, out = r[active], active, active + 1
        start = [batch.coordinates(inc, lengths[inc] - ra, k) for k in range(3)]
        end = [batch.coordinates(out, ra, k) for k in range(3)]
        corner = batch.coordinates(inc, lengths[inc])
        corner_q = batch.configurations(inc, lengths[inc])
        candidates = [
            CornerBlend.hermite(
                space,
                corner_q[j],
                corner[j],
                (start[0][j], start[1][j], start[2][j]),
                (end[0][j], end[1][j], end[2][j]),
                spans[i].b - ra[j],
                2 * ra[j],
            )
            for j, i in enumerate(active)
        ]
        m = len(active)
        blend_batch = BlendBatch(candidates)
        rows = np.repeat(np.arange(m), u.size)
        sigma = np.outer(2 * ra, u).ravel()
        speed = np.linalg.norm(blend_batch.coordinates(rows, sigma, 1), axis=1)
        slow = speed.reshape(m, -1).min(axis=1) < options.min_speed_ratio * np.minimum(
            np.linalg.norm(start[1], axis=1), np.linalg.norm(end[1], axis=1)
        )
        half = ra[rows]
        planned = np.where(
            sigma <= half,
            batch.coordinates(inc[rows], lengths[inc][rows] - half + np.minimum(sigma, half))[:, 2],
            batch.coordinates(out[rows], np.maximum(sigma - half, 0.0))[:, 2],
        )
        theta = blend_batch.coordinates(rows, sigma)[:, 2]
        deviation = np.abs(theta - planned).reshape(m, -1).max(axis=1)
        wide = ~slow & (deviation > options.max_heading_deviation)
        r[active[wide]] *= 0.95 * options.max_heading_deviation / deviation[wide]
        fit = np.flatnonzero(~slow & ~wide)
        hit = np.zeros(m, dtype=bool)
        if problem is not None and fit.size:
            fitting = BlendBatch([candidates[j] for j in fit])
            srows, ssigma = batch_samples(fitting, options.check_step, robot_radius(problem))
            hits = sample_collisions(
                problem, fitting.configurations(srows, ssigma), options.check_step
            )
            hit[fit[np.unique(srows[hits])]] = True
        for j in fit[~hit[fit]]:
            blends[active[j]] = candidates[j]
        collided = active[hit]
        refused[collided] = True
        tries[collided] += 1
        r[collided] *= 0.5
        again = wide | (hit & (tries[active] <= options.attempts))
        active = active[again & (r[active] > 1e-6)]
    refused &= np.array([b is None for b in blends])
    return blends, refused


def _turn(before: PathSpan, after: PathSpan, weight: float) -> TurnInPlace:
    end = before.coordinates(np.array([before.length]))[0]
    q = before.configurations(np.array([before.length]))[0]
    return TurnInPlace(q, end[:2], end[2], after.start_heading, weight, before.b)


def build_root_curve(
    path: object,
    root_joint: str | None = None,
    problem: Problem | None = None,
    options: RootPathOptions | None = None,
) -> RootCurve:
    """The curve the character walks along ``path`` (see the module docstring).

    With a ``problem``, blends are checked against its scene (:func:`sample_collisions`);
    without one there is no scene to leave and blends are only bounded in heading.
    """
    options = options if options is not None else RootPathOptions()
    path, theta0 = as_root_path(path, root_joint, problem, options)
    spans = _spans(path, theta0)
    translation = path.space.nq == 2
    if translation:
        blends, refused = [None] * (len(spans) - 1), np.zeros(len(spans) - 1, dtype=bool)
    else:
        blends, refused = _blend_corners(spans, options.blend, problem)
    curve = RootCurve(path, [])
    curve.refused_blends = int(refused.sum())
    section: list[RootPiece] = []
    cut_start = 0.0  # part of the current span taken by the blend at its start
    for i, span in enumerate(spans):
        blend = blends[i] if i < len(blends) else None
        end_cut = 0.5 * blend.length if blend is not None else 0.0
        piece = span.trimmed(cut_start, end_cut)
        if piece is not None:
            section.append(piece)
        if blend is not None:
            section.append(blend)
            curve.blends += 1
            cut_start = end_cut
            continue
        cut_start = 0.0
        if section:
            curve.sections.append(section)
        section = []
        if i + 1 < len(spans):
            curve.stops += 1
            if translation:
                turn = _turn(span, spans[i + 1], options.rotation_radius)
                if turn.length > 1e-9:
                    curve.sections.append([turn])
    if section:
        curve.sections.append(section)
    log.info(
        "root curve: %d corner(s) blended, %d stop(s), %d blend(s) refused as colliding",
        curve.blends,
        curve.stops,
        curve.refused_blends,
    )
    return curve


def refuse_collisions(
    problem: Problem,
    configurations: np.ndarray,
    step: float,
    where: Callable[[int], str],
    curve: SampledCurve | None = None,
    params: np.ndarray | None = None,
) -> None:
    """Raise :class:`RootPathError` at the first of ``configurations`` (samples of a curve,
    see :func:`first_collision`) that is not collision free; ``where(i)`` names sample ``i``."""
    bad = first_collision(problem, configurations, step, curve, params)
    if bad is not None:
        q = configurations[bad]
        raise RootPathError(
            f"{_name(problem)}{where(bad)}, configuration {np.round(q, 6).tolist()}, is not "
            f"collision free: {collision_detail(problem, q, step)}"
        )


def check_root_path(
    path: object,
    problem: Problem,
    root_joint: str | None = None,
    options: RootPathOptions | None = None,
) -> None:
    """Refuse a root path that is not collision free in ``problem``'s scene.

    The waypoints, then the path between them (through its own ``eval_many``), are checked
    with :func:`first_collision` at ``options.blend.check_step``; the error names the first
    colliding waypoint (or the waypoints around the first colliding sample), its
    configuration and the colliding pair."""
    options = options if options is not None else RootPathOptions()
    step = options.blend.check_step
    path, _ = as_root_path(path, root_joint, problem, options)
    waypoints = np.asarray(path.waypoints, dtype=float)
    n = len(waypoints)
    refuse_collisions(problem, waypoints, step, lambda i: f"root path waypoint {i} (of {n})")
    knots, index = _distinct_knots(path)
    segments = SpanBatch(PathSpan.spans(path, knots, None))
    rows, sigma = batch_samples(segments, step, robot_radius(problem))
    lengths = segments.lengths

    def row_sigma(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        # u = row + σ / length: one increasing parameter over the segments end to end
        row = np.clip(np.floor(u).astype(int), 0, len(lengths) - 1)
        return row, np.clip(u - row, 0.0, 1.0) * lengths[row]

    curve = SampledCurve(
        lambda u: segments.configurations(*row_sigma(u)),
        lambda u: segments.coordinates(*row_sigma(u)),
        robot_radius(problem),
    )
    refuse_collisions(
        problem,
        segments.configurations(rows, sigma),
        step,
        lambda i: f"root path between waypoints {index[rows[i]]} and {index[rows[i] + 1]} (of {n})",
        curve,
        rows + sigma / lengths[rows],
    )


def _name(problem: Problem) -> str:
    name = getattr(problem, "name", None)
    return f"{name}: " if name else ""
