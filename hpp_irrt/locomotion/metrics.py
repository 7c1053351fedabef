"""Measures of a walking animation: foot slip and foot heights.

The foot is rigid and rolls on the floor about its heel, lies flat, then rolls about its toe.
A foot that rolls without slipping has a contact point of zero velocity, so the **slip** of a
stance phase is the horizontal distance travelled by the foot's contact points:

``slip = Σ_k max_{c ∈ C_k} ‖P_c(k+1) − P_c(k)‖_xy``

over the consecutive frames ``k, k+1`` of the stance, ``P_c`` the world position of the
heel or toe sole point ``c`` and ``C_k`` the points on the floor at frame ``k`` (within
``contact_tolerance`` of the lowest one). Units: metres.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .human import HumanModel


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
