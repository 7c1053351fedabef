"""How fast the points of a robot move when its configuration moves: lever arms per joint.

For a tangent vector ``v`` split into joint blocks ``v_b`` (a translation, a rotation, one
revolute angle...), every point of the robot moves at a speed of at most
``Σ_b c_b·‖v_b‖``: ``c_b = 1`` for a translation (prismatic) block, and for a rotation block
the *lever arm* ``c_b``, the largest distance from the joint's axis (or origin) to any point
of the bodies it carries. With the natural metric's weights ``w_b`` (1 for translations,
``w`` for rotations, m/rad), Cauchy–Schwarz gives the bound per metre of metric length

``κ = √(Σ_b (c_b / w_b)²)``   (a rigid free flyer of radius ``r``: ``κ = √(1 + r²/w²)``),

which :class:`~hpp_irrt.spaces.configuration_space.ConfigurationSpace` computes from the
lever arms given here (``point_speed``).

Lever arms are computed from the collision geometry: for the root joint from the corners
of each geometry's bounding box in the root frame (exact for a rigid robot); for a joint
deeper in a chain, by the sum of the joint placements down to each geometry plus the
travel of the prismatic joints in between and the geometry's own extent — a bound that
holds in every configuration. A planar root turns about z only: its lever arm is the
horizontal radius.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..errors import ModelError


def _corner_norms(
    geometry_object: pin.GeometryObject, placement: pin.SE3, horizontal: bool
) -> float:
    geometry = geometry_object.geometry
    geometry.computeLocalAABB()
    lo, hi = np.asarray(geometry.aabb_local.min_), np.asarray(geometry.aabb_local.max_)
    corners = np.array(np.meshgrid(*zip(lo, hi, strict=True))).T.reshape(-1, 3)
    points = corners @ placement.rotation.T + placement.translation
    return float(np.max(np.linalg.norm(points[:, :2] if horizontal else points, axis=1)))


def _set_arms(arms: np.ndarray, joint, iv: int, reach: float, name: str) -> None:
    """Lever arms of one joint's tangent coordinates (composite joints piece by piece)."""
    kind = joint.shortname()
    if kind == "JointModelFreeFlyer":
        arms[iv + 3 : iv + 6] = reach
    elif kind == "JointModelPlanar":
        arms[iv + 2] = reach
    elif kind == "JointModelComposite":
        for sub in joint.extract().joints:
            _set_arms(arms, sub, iv, reach, name)
            iv += sub.nv
    elif kind == "JointModelSpherical" or kind.startswith("JointModelR"):
        arms[iv : iv + joint.nv] = reach
    elif not (kind.startswith("JointModelP") or kind == "JointModelTranslation"):
        raise ModelError(
            f"joint {name!r} ({kind}): no point-speed bound for this joint type, so edges "
            "cannot be certified collision free"
        )


def lever_arms(model: pin.Model, collision_model: pin.GeometryModel) -> np.ndarray:
    """Lever arm (m) of each tangent coordinate of ``model`` (1 for translations)."""
    arms = np.ones(model.nv)
    data = model.createData()
    q = pin.neutral(model)
    pin.forwardKinematics(model, data, q)
    children = {j: [] for j in range(model.njoints)}
    for j in range(1, model.njoints):
        children[model.parents[j]].append(j)

    def subtree(j: int) -> list[int]:
        out, stack = [], [j]
        while stack:
            k = stack.pop()
            out.append(k)
            stack.extend(children[k])
        return out

    for j in range(1, model.njoints):
        joint = model.joints[j]
        name = joint.shortname()
        below = set(subtree(j))
        reach = 0.0
        for g in collision_model.geometryObjects:
            if g.parentJoint not in below:
                continue
            if g.parentJoint == j:
                # rigid with respect to joint j: exact corners in joint j's frame
                placement = data.oMi[j].actInv(data.oMi[g.parentJoint]) * g.placement
                reach = max(reach, _corner_norms(g, placement, name == "JointModelPlanar"))
                continue
            chain, k = 0.0, g.parentJoint
            while k != j:
                chain += float(np.linalg.norm(model.jointPlacements[k].translation))
                if model.joints[k].shortname().startswith("JointModelP") and model.joints[k].nq:
                    iq = model.joints[k].idx_q
                    chain += float(
                        np.max(np.abs([model.lowerPositionLimit[iq], model.upperPositionLimit[iq]]))
                    )
                k = model.parents[k]
            reach = max(reach, chain + _corner_norms(g, g.placement, False))
        _set_arms(arms, joint, joint.idx_v, reach, model.names[j])
    return arms
