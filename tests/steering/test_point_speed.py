"""Lever arms bound the speed of every robot point, rigid or articulated."""

import numpy as np
import pinocchio as pin
import pytest

from hpp_irrt import ConfigurationSpace
from hpp_irrt.model import make_root_joint
from hpp_irrt.steering import StraightPaths
from hpp_irrt.steering.point_speed import lever_arms


def arm_robot():
    """A free-flying base with a two-link arm (revolute, revolute) carrying boxes."""
    import coal

    model = pin.Model()
    root = model.addJoint(0, make_root_joint("freeflyer"), pin.SE3.Identity(), "root")
    j1 = model.addJoint(root, pin.JointModelRZ(), pin.SE3(np.eye(3), np.array([0.2, 0, 0])), "j1")
    j2 = model.addJoint(j1, pin.JointModelRY(), pin.SE3(np.eye(3), np.array([0.5, 0, 0])), "j2")
    geometry = pin.GeometryModel()
    for joint, size, offset in ((root, 0.2, 0.0), (j1, 0.5, 0.25), (j2, 0.4, 0.2)):
        obj = pin.GeometryObject(
            f"box{joint}",
            joint,
            pin.SE3(np.eye(3), np.array([offset, 0, 0])),
            coal.Box(size, 0.05, 0.05),
        )
        geometry.addGeometryObject(obj)
    return model, geometry


def test_articulated_chain_points_never_outrun_the_bound():
    model, geometry = arm_robot()
    arms = lever_arms(model, geometry)
    lower = np.r_[-2 * np.ones(3), -np.ones(4), -np.pi, -np.pi]
    upper = np.r_[2 * np.ones(3), np.ones(4), np.pi, np.pi]
    space = ConfigurationSpace(model, lower, upper, rotation_weight=0.5, lever_arms=arms)
    rng = np.random.default_rng(0)
    Q0, Q1 = space.sample(rng, 60), space.sample(rng, 60)
    paths = StraightPaths(space, Q0, Q1)
    data, gdata = model.createData(), geometry.createData()
    corners = []
    for obj in geometry.geometryObjects:
        half = np.asarray(obj.geometry.halfSide)
        corners.append(np.array(np.meshgrid(*zip(-half, half, strict=True))).T.reshape(-1, 3))
    worst = 0.0
    for k in range(len(paths)):
        t = np.linspace(0, paths.length[k], 400)
        Q = paths.eval(np.full(t.size, k), t)
        points = []
        for q in Q:
            pin.updateGeometryPlacements(model, data, geometry, gdata, q)
            points.append(
                np.concatenate(
                    [
                        c @ gdata.oMg[i].rotation.T + gdata.oMg[i].translation
                        for i, c in enumerate(corners)
                    ]
                )
            )
        points = np.array(points)
        speed = np.linalg.norm(np.diff(points, axis=0), axis=2).max(axis=1) / np.diff(t)
        worst = max(worst, speed.max() / paths.speed_bound()[k])
    assert worst <= 1.0 + 1e-6
    assert arms[6] > 0.8 and arms[7] > 0.3  # the arm's joints carry the links beyond them


def test_unsupported_joint_is_refused():
    from hpp_irrt.errors import ModelError

    model = pin.Model()
    model.addJoint(0, pin.JointModelHZ(0.1), pin.SE3.Identity(), "screw")
    geometry = pin.GeometryModel()
    with pytest.raises(ModelError, match="screw.*cannot be certified"):
        lever_arms(model, geometry)
