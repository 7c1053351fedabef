"""Measures of a walk: foot slip and foot heights of the animation; how the root trajectory
walks (forwards, sideways, backwards, curvature, heading reversals, stops); and the clearance
of the animated ``human`` model's own meshes to the furniture.

Foot slip

The foot is rigid and rolls on the floor about its heel, lies flat, then rolls about its toe.
A foot that rolls without slipping has a contact point of zero velocity, so the **slip** of a
stance phase is the horizontal distance travelled by the foot's contact points:

``slip = Σ_k max_{c ∈ C_k} ‖P_c(k+1) − P_c(k)‖_xy``

over the consecutive frames ``k, k+1`` of the stance, ``P_c`` the world position of the
heel or toe sole point ``c`` and ``C_k`` the points on the floor at frame ``k`` (within
``contact_tolerance`` of the lowest one). Units: metres.

Walk quality (:func:`walk_quality`, on a root trajectory sampled every ``step`` seconds)
    With the body-frame translational velocity ``(v, v_l)`` at angle ``α = atan2(v_l, v)``,
    the walk is *forwards* where ``|α| ≤ 45°``, *backwards* where ``|α| ≥ 135°``, *sideways*
    in between; shares are fractions of the distance walked (``∫ ‖(v, v_l)‖ dt``). The
    curvature of the walked ``(x, y)`` path is ``κ = |ẋÿ − ẏẍ| / ‖ṗ‖³``, taken where
    ``‖ṗ‖ ≥ min_speed`` (a turn at rest has no curvature: it is counted in ``stops``). A
    *heading reversal* is a change of turning direction after a turn of at least
    ``min_turn`` (a zig-zag of the heading); *stops* are the rests inside the walk (the
    boundaries between the trajectory's rest-to-rest sections).

Human clearance (:func:`human_clearance`)
    The human's visual meshes against the scene's collision objects, one geometry model.
    Frames in contact come from one batched ``computeCollisionsInParallel`` call at zero
    margin. Exact mesh distances cost ~1 s per frame (hundreds of mesh–box pairs), so the
    minimum distance is found by bisection on the security margin instead: a frame
    collides with margin ``m`` iff its clearance is below ``m``; each step checks, in one
    batched call, only the frames still below the upper bound.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ..resources import package_dirs
from ..validation.collision import history_free
from .human import HumanModel

if TYPE_CHECKING:  # pragma: no cover
    from .animation import Animation
    from .trajectory import RootTrajectory


@dataclass(frozen=True)
class StanceSlip:
    """Slip (m) of foot ``foot`` (0 left, 1 right) over frames ``start..end`` (inclusive)."""

    foot: int
    start: int
    end: int
    slip: float


def sole_points(human: HumanModel, q: np.ndarray) -> np.ndarray:
    """World positions of the heel and toe sole points: ``(F, 2 feet, 2 points, 3)``."""
    model = human.model
    data = model.createData()
    pts = np.stack([human.foot.heel, human.foot.toe])
    out = np.zeros((q.shape[0], 2, 2, 3))
    for k in range(q.shape[0]):
        pin.forwardKinematics(model, data, q[k])
        for f in range(2):
            m = pin.updateFramePlacement(model, data, int(human.foot_frames[f]))
            out[k, f] = pts @ m.rotation.T + m.translation
    return out


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Inclusive ``(start, end)`` of the runs of True that do not touch the array ends."""
    m = np.concatenate([[False], mask.astype(bool), [False]])
    d = np.diff(m.astype(int))
    starts, ends = np.where(d == 1)[0], np.where(d == -1)[0] - 1
    return [
        (int(s), int(e)) for s, e in zip(starts, ends, strict=True) if s > 0 and e < mask.size - 1
    ]


def stance_slip(
    human: HumanModel,
    q: np.ndarray,
    stance: np.ndarray,
    contact_tolerance: float = 2e-3,
    points: np.ndarray | None = None,
) -> list[StanceSlip]:
    """Slip of every complete stance phase (runs of ``stance[:, f]`` not cut by the ends)."""
    pts = sole_points(human, q) if points is None else points
    out = []
    for f in range(2):
        for s, e in _runs(stance[:, f]):
            total = 0.0
            for k in range(s, e):
                z = pts[k, f, :, 2]
                on = z <= z.min() + contact_tolerance
                d = np.linalg.norm(pts[k + 1, f, on, :2] - pts[k, f, on, :2], axis=1)
                total += float(d.max())
            out.append(StanceSlip(f, s, e, total))
    return out


def stance_heights(stance: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Height (m) of the lowest sole point of each foot at the frames where it is in stance;
    0 means on the floor."""
    low = points[..., 2].min(axis=2)  # (F, 2)
    return low[stance]


# -- walk quality ---------------------------------------------------------------------------


@dataclass(frozen=True)
class WalkQuality:
    """How a root trajectory walks (see the module docstring); shares sum to 1."""

    duration: float  # s
    distance: float  # m walked (translation)
    forward_share: float
    sideways_share: float
    backward_share: float
    max_curvature: float  # 1/m
    heading_reversals: int
    stops: int

    @property
    def backward_or_sideways_share(self) -> float:
        return self.sideways_share + self.backward_share


def heading_reversals(theta: np.ndarray, min_turn: float) -> int:
    """Changes of turning direction of an (unwrapped) heading sequence, each after a turn of
    at least ``min_turn`` rad (hysteresis: smaller wiggles do not count)."""
    direction, extreme, anchor, count = 0, theta[0], theta[0], 0
    for value in theta[1:]:
        if direction == 0:
            if abs(value - anchor) >= min_turn:
                direction, extreme = int(np.sign(value - anchor)), value
            continue
        if direction * (value - extreme) > 0:
            extreme = value
        elif abs(value - extreme) >= min_turn:
            count += 1
            direction, extreme = -direction, value
    return count


def walk_quality(
    trajectory: RootTrajectory,
    step: float = 0.01,
    min_speed: float = 0.05,
    min_turn: float = float(np.radians(10.0)),
) -> WalkQuality:
    """Quality measures of a root trajectory, sampled every ``step`` seconds (shares and
    curvature at the middle of each step)."""
    n = max(1, int(np.ceil(trajectory.duration / step)))
    edges = np.linspace(0.0, trajectory.duration, n + 1)
    t = 0.5 * (edges[1:] + edges[:-1])
    c = trajectory.controls(t)
    ds = np.hypot(c[:, 0], c[:, 2]) * np.diff(edges)
    alpha = np.abs(np.arctan2(c[:, 2], c[:, 0]))
    total = float(ds.sum())
    share = [float(ds[m].sum()) / total if total > 0 else 0.0 for m in _direction_masks(alpha)]
    dq, ddq = trajectory(t, 1), trajectory(t, 2)
    v = np.hypot(dq[:, 0], dq[:, 1])
    moving = v >= min_speed
    kappa = np.abs(dq[:, 0] * ddq[:, 1] - dq[:, 1] * ddq[:, 0])[moving] / v[moving] ** 3
    return WalkQuality(
        duration=float(trajectory.duration),
        distance=total,
        forward_share=share[0],
        sideways_share=share[1],
        backward_share=share[2],
        max_curvature=float(kappa.max(initial=0.0)),
        heading_reversals=heading_reversals(trajectory(edges)[:, 2], min_turn),
        stops=len(trajectory.sections) - 1,
    )


def _direction_masks(alpha: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    forward = alpha <= np.pi / 4
    backward = alpha >= 3 * np.pi / 4
    return forward, ~forward & ~backward, backward


# -- clearance of the human's meshes --------------------------------------------------------


@dataclass(frozen=True)
class HumanClearance:
    """Clearance (m) of the animated human's meshes to the scene over the frames: the
    smallest (0 when some frame is in contact, within ``resolution``), the number of frames
    in contact, the frame and the pair closest to the scene."""

    min_distance: float
    frames_in_contact: int
    frames: int
    closest_frame: int
    closest_pair: tuple[str, str]


def human_scene_geometry(
    human: HumanModel, obstacles: list[pin.GeometryObject]
) -> pin.GeometryModel:
    """The human's visual meshes and the obstacles (world-fixed) in one geometry model, with
    a collision pair between every mesh and every obstacle."""
    try:
        meshes = pin.buildGeomFromUrdf(
            human.model,
            str(human.urdf_path),
            pin.GeometryType.VISUAL,
            package_dirs=package_dirs(),
        )
    except (ValueError, RuntimeError) as exc:
        raise ValueError(f"cannot load the meshes of {human.urdf_path}: {exc}") from exc
    geom = pin.GeometryModel()
    body = [geom.addGeometryObject(pin.GeometryObject(o)) for o in meshes.geometryObjects]
    scene = [geom.addGeometryObject(pin.GeometryObject(o)) for o in obstacles]
    for a in body:
        for b in scene:
            geom.addCollisionPair(pin.CollisionPair(a, b))
    return geom


class _MarginChecks:
    """Batched collision checks of human configurations at a settable security margin."""

    def __init__(self, human: HumanModel, geom: pin.GeometryModel, threads: int) -> None:
        self.human, self.geom, self.threads = human, geom, threads
        self.pool = pin.GeometryPool(human.model, geom, threads)
        self.data = human.model.createData()
        self.geometry_data = geom.createData()

    def collide(self, q: np.ndarray, margin: float) -> np.ndarray:
        for gdata in self.pool.getGeometryDatas():
            history_free(gdata, margin)
        hits = pin.computeCollisionsInParallel(
            self.threads, self.pool, np.asfortranarray(q.T), True
        )
        return np.asarray(hits, dtype=bool)

    def pair(self, q: np.ndarray, margin: float) -> tuple[str, str]:
        """The first pair colliding at ``q`` with ``margin`` (names)."""
        history_free(self.geometry_data, margin)
        model = self.human.model
        pin.computeCollisions(model, self.data, self.geom, self.geometry_data, q, False)
        objects = self.geom.geometryObjects
        for k, p in enumerate(self.geom.collisionPairs):
            if self.geometry_data.collisionResults[k].isCollision():
                return objects[p.first].name, objects[p.second].name
        return "", ""


def human_clearance(
    animation: Animation,
    obstacles: list[pin.GeometryObject],
    human: HumanModel | None = None,
    resolution: float = 5e-4,
    max_distance: float = 1.0,
    threads: int | None = None,
) -> HumanClearance:
    """Clearance of the animated human's meshes to ``obstacles`` (e.g. a problem's
    ``scene.collision_objects``) over every frame of ``animation``; distances beyond
    ``max_distance`` are reported as ``max_distance``."""
    human = human if human is not None else animation.human
    if human is None:
        raise ValueError("human_clearance needs the animation's human model")
    checks = _MarginChecks(
        human, human_scene_geometry(human, obstacles), threads or os.cpu_count() or 1
    )
    q = np.asarray(animation.configurations)
    contact = checks.collide(q, 0.0)
    if contact.any():
        k = int(np.flatnonzero(contact)[0])
        return HumanClearance(0.0, int(contact.sum()), len(q), k, checks.pair(q[k], 0.0))
    lo, hi = 0.0, max_distance
    candidates = np.flatnonzero(checks.collide(q, hi))
    if candidates.size == 0:
        return HumanClearance(max_distance, 0, len(q), -1, ("", ""))
    while hi - lo > resolution:
        mid = 0.5 * (lo + hi)
        hits = checks.collide(q[candidates], mid)
        if hits.any():
            hi, candidates = mid, candidates[hits]
        else:
            lo = mid
    k = int(candidates[0])
    return HumanClearance(0.5 * (lo + hi), 0, len(q), k, checks.pair(q[k], hi))
