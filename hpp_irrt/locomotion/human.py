"""The animated character: example-robot-data's ``human`` model with a free-flyer root.

Frames and conventions
----------------------
* World frame: Z up, metres. The floor is the plane ``z = 0``.
* Body frame ``B``: the planar root pose ``(x, y, θ)`` of the character on the floor,
  ``x`` forward, ``y`` to the left, ``z`` up (the bounding box of the planner).
* ``human.urdf`` follows the ISB convention: every link frame has ``x`` forward, ``y`` up and
  ``z`` to the right; flexion is a rotation about the local ``z`` axis (hip, knee with a
  ``-z`` axis, ankle, lumbar, shoulder, elbow). The constant rotation
  ``R_BM = Rx(+90°)`` maps model axes into body axes (model ``y`` up -> body ``z``,
  model ``z`` right -> body ``-y``).
* The free-flyer configuration ``q[:7] = [t, quat(x, y, z, w)]`` is the world pose of the
  root link ``middle_pelvis``: ``M_pelvis = M_B · M_offset · R_BM`` where ``M_offset`` is the
  gait's pelvis motion in the body frame.

Legs are indexed ``0 = left``, ``1 = right`` everywhere in this subpackage. A leg has six
joints (hip Z, X, Y, knee Z, ankle Z, X), so a 6-D foot pose fixes it: the stance feet are
enforced by inverse kinematics (:mod:`hpp_irrt.locomotion.ik`).

The foot sole is flat in ``human.urdf``'s foot mesh: in the foot frame it lies at
``y = -0.0765 m`` between the heel ``x = -0.064 m`` and the toe tip ``x = 0.207 m``; we read
those bounds from the mesh itself.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from .. import resources
from .errors import HumanModelError

log = logging.getLogger(__name__)

LEG_JOINTS: tuple[tuple[str, ...], tuple[str, ...]] = tuple(
    tuple(f"{side}_{j}" for j in ("hip_Z", "hip_X", "hip_Y", "knee_Z", "ankle_Z", "ankle_X"))
    for side in ("left", "right")
)  # type: ignore[assignment]
FOOT_LINKS = ("left_foot", "right_foot")
PELVIS_LINK = "middle_pelvis"
SIDES = ("left", "right")

#: Rotation from model (ISB, Y up) axes to body (Z up) axes: Rx(+90°).
R_BODY_MODEL = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


def default_human_urdf() -> Path:
    """Path of example-robot-data's ``human.urdf``."""
    return resources.example_robot_data_dir() / "human_description" / "robots" / "human.urdf"


@dataclass(frozen=True)
class FootGeometry:
    """Sole of a foot in its link frame (model axes, metres).

    ``heel`` and ``toe`` are the two pivot points of the foot rockers, on the sole line
    ``y = sole_y``; ``ankle_height`` is the height of the ankle (the foot frame origin)
    above the floor when the foot is flat.
    """

    heel: np.ndarray
    toe: np.ndarray
    sole_y: float
    half_width: float

    @property
    def ankle_height(self) -> float:
        return -self.sole_y


class HumanModel:
    """Pinocchio model of the character and the indices the animation needs.

    Attributes
    ----------
    model, data:
        Pinocchio model (free-flyer root, nq 43, nv 42) and its data.
    urdf_path:
        The URDF it was loaded from.
    actuated_q, actuated_v:
        Index arrays of the 36 revolute joints in ``q`` and ``v`` (model order).
    leg_q, leg_v:
        ``(2, 6)`` index arrays of the leg joints (left, right) in ``q`` and ``v``.
    foot_frames:
        Frame ids of ``left_foot`` and ``right_foot``.
    hip_offsets:
        ``(2, 3)`` hip joint centres in the pelvis frame (model axes).
    thigh, shank:
        Segment lengths (m); ``leg_length = thigh + shank`` is Boulic's ``Ht``.
    foot:
        :class:`FootGeometry` of the sole (identical for both feet).
    """

    def __init__(self, urdf_path: str | Path | None = None) -> None:
        path = Path(urdf_path) if urdf_path is not None else None
        if path is None:
            try:
                path = default_human_urdf()
            except Exception as exc:  # ModelError from resources
                raise HumanModelError(
                    f"cannot locate example-robot-data's human.urdf: {exc}"
                ) from exc
        if not path.is_file():
            raise HumanModelError(f"human model not found: {path} is not a file")
        try:
            text = path.read_text()
        except (OSError, UnicodeDecodeError) as exc:
            raise HumanModelError(f"human model {path} is unreadable: {exc}") from exc
        try:
            model = pin.buildModelFromXML(text, pin.JointModelFreeFlyer())
        except Exception as exc:  # Pinocchio raises ValueError / RuntimeError on bad XML
            raise HumanModelError(f"human model {path} is not a valid URDF: {exc}") from exc
        self.urdf_path = path
        self.model = model
        self.data = model.createData()
        self._check_and_index()
        self.foot = self._foot_geometry()

    # ------------------------------------------------------------------ indices
    def _joint_id(self, name: str) -> int:
        if not self.model.existJointName(name):
            raise HumanModelError(f"human model {self.urdf_path} has no joint {name!r}")
        return self.model.getJointId(name)

    def _check_and_index(self) -> None:
        m = self.model
        if m.nq != 43 or m.nv != 42:
            log.warning(
                "human model %s has nq %d, nv %d (expected 43, 42)", self.urdf_path, m.nq, m.nv
            )
        act_q, act_v, names = [], [], []
        for jid in range(2, m.njoints):
            if m.joints[jid].nq != 1:
                raise HumanModelError(f"joint {m.names[jid]!r} of {self.urdf_path} is not revolute")
            act_q.append(m.idx_qs[jid])
            act_v.append(m.idx_vs[jid])
            names.append(m.names[jid])
        self.actuated_q = np.array(act_q)
        self.actuated_v = np.array(act_v)
        self.actuated_names: tuple[str, ...] = tuple(names)
        self.leg_q = np.array([[m.idx_qs[self._joint_id(n)] for n in leg] for leg in LEG_JOINTS])
        self.leg_v = np.array([[m.idx_vs[self._joint_id(n)] for n in leg] for leg in LEG_JOINTS])
        for name in FOOT_LINKS + (PELVIS_LINK,):
            if not m.existFrame(name):
                raise HumanModelError(f"human model {self.urdf_path} has no link {name!r}")
        self.foot_frames = np.array([m.getFrameId(n) for n in FOOT_LINKS])
        self.lower = m.lowerPositionLimit.copy()
        self.upper = m.upperPositionLimit.copy()
        # Segment lengths from the joint placements (knee below hip, ankle below knee).
        hips = [self._joint_id(leg[0]) for leg in LEG_JOINTS]
        knees = [self._joint_id(leg[3]) for leg in LEG_JOINTS]
        ankles = [self._joint_id(leg[4]) for leg in LEG_JOINTS]
        self.hip_offsets = np.array([m.jointPlacements[h].translation for h in hips])
        self.thigh = float(np.linalg.norm(m.jointPlacements[knees[0]].translation))
        self.shank = float(np.linalg.norm(m.jointPlacements[ankles[0]].translation))
        self.leg_length = self.thigh + self.shank
        # Actuated-joint index of every leg joint (for arrays of the 36 joint angles).
        pos = {int(iq): k for k, iq in enumerate(self.actuated_q)}
        self.leg_actuated = np.array([[pos[int(i)] for i in row] for row in self.leg_q])
        self.joint_lower = self.lower[self.actuated_q]
        self.joint_upper = self.upper[self.actuated_q]

    def actuated_index(self, joint_name: str) -> int:
        """Column of ``joint_name`` in arrays of the 36 actuated joint angles."""
        try:
            return self.actuated_names.index(joint_name)
        except ValueError as exc:
            raise HumanModelError(f"human model has no actuated joint {joint_name!r}") from exc

    def _foot_geometry(self) -> FootGeometry:
        """Sole of the foot from the visual mesh, or example-robot-data's known values."""
        heel = np.array([-0.055, -0.0765, 0.0])
        toe = np.array([0.19, -0.0765, 0.0])
        half_width = 0.055
        try:
            geom = pin.buildGeomFromUrdf(
                self.model,
                str(self.urdf_path),
                pin.GeometryType.VISUAL,
                package_dirs=[str(p) for p in _package_dirs()],
            )
            gid = next(
                i
                for i, g in enumerate(geom.geometryObjects)
                if self.model.frames[g.parentFrame].name == FOOT_LINKS[0]
            )
            obj = geom.geometryObjects[gid]
            verts = np.asarray(obj.geometry.vertices())
            verts = verts @ obj.placement.rotation.T + obj.placement.translation
            lo, hi = verts.min(axis=0), verts.max(axis=0)
            # Pivots 1 cm inside the sole's ends: the rounded heel and the toe tip.
            heel = np.array([lo[0] + 0.01, lo[1], 0.0])
            toe = np.array([hi[0] - 0.015, lo[1], 0.0])
            half_width = 0.5 * float(hi[2] - lo[2])
        except Exception as exc:  # no coal mesh support, missing mesh: keep the defaults
            log.warning(
                "foot mesh of %s not readable (%s): default sole geometry", self.urdf_path, exc
            )
        return FootGeometry(heel=heel, toe=toe, sole_y=float(heel[1]), half_width=half_width)

    # ------------------------------------------------------------------ helpers
    def neutral(self) -> np.ndarray:
        return pin.neutral(self.model)

    def clip(self, q: np.ndarray) -> np.ndarray:
        """``q`` with the revolute joints clipped to their URDF limits."""
        q = q.copy()
        q[self.actuated_q] = np.clip(q[self.actuated_q], self.joint_lower, self.joint_upper)
        return q


def _package_dirs() -> list[Path]:
    try:
        return [resources.cmeel_share_dir()]
    except Exception:
        return []
