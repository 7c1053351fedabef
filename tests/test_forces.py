"""Fa points from q_user to the label-weighted centre of mass; Fu is the tangent displacement."""

import numpy as np
import pinocchio as pin
import pytest

from hpp_irrt.forces import ForceOptions, compute_forces, label_weights
from hpp_irrt.model import make_root_joint
from hpp_irrt.spaces.configuration_space import ConfigurationSpace


def space_of(kind):
    model = pin.Model()
    model.addJoint(0, make_root_joint(kind), pin.SE3.Identity(), "root")
    return ConfigurationSpace(model, -5 * np.ones(model.nq), 5 * np.ones(model.nq), 0.5)


def se3(xyz, rpy):
    return pin.SE3ToXYZQUAT(pin.SE3(pin.rpy.rpyToMatrix(*rpy), np.array(xyz, dtype=float)))


def test_label_weights():
    w = label_weights(np.array([0, 1, 3]), np.array([1.0, 1.0, np.inf]), 0.5)
    np.testing.assert_allclose(w, [1 / 1.5, 1 / 3.0, 1 / 2.0])


def test_fa_on_se3_against_a_hand_computation():
    space = space_of("freeflyer")
    q_user = se3([0, 0, 0], [0, 0, 0])
    # two nodes: +1 m along x, and a pure rotation of 0.6 rad about z; labels favour the first
    nodes = np.array([se3([1, 0, 0], [0, 0, 0]), se3([0, 0, 0], [0, 0, 0.6])])
    collisions, goal = np.array([0, 1]), np.array([0.0, 0.0])
    options = ForceOptions(alpha=0.5, goal_epsilon=1.0)
    f = compute_forces(space, q_user, q_user, nodes, collisions, goal, options)
    # weights 1/(1*1) = 1 and 1/(2*1) = 0.5, so the COM tangent is
    # (1*(1,0,0,0,0,0) + 0.5*(0,0,0,0,0,0.6)) / 1.5
    expected = np.array([1, 0, 0, 0, 0, 0.3]) / 1.5
    np.testing.assert_allclose(f.fa, expected, atol=1e-12)
    np.testing.assert_allclose(space.difference(q_user, f.com), f.fa, atol=1e-12)
    np.testing.assert_allclose(f.fu, 0, atol=1e-12)
    np.testing.assert_allclose(f.fr, 0.5 * expected, atol=1e-12)


def test_fa_on_se3_with_a_rotated_user_is_expressed_in_the_users_tangent():
    space = space_of("freeflyer")
    q_user = se3([1, 2, 3], [0.3, -0.2, 1.0])
    node = se3([1.5, 2, 3], [0.3, -0.2, 1.4])
    f = compute_forces(
        space, q_user, q_user, node[None, :], np.zeros(1), np.zeros(1), ForceOptions()
    )
    np.testing.assert_allclose(space.integrate(q_user, f.fa), node, atol=1e-12)


def test_fa_and_fu_on_the_planar_space():
    space = space_of("planar")

    def planar(x, y, th):
        return np.array([x, y, np.cos(th), np.sin(th)])

    q_user = planar(0, 0, 3.0)
    nodes = np.array(
        [planar(2, 0, 3.0), planar(0, 0, -3.0)]
    )  # -3.0 is 2π-6 = 0.283 rad beyond +3.0
    f = compute_forces(
        space,
        q_user,
        planar(-0.4, 0, 3.0),
        nodes,
        np.array([0, 0]),
        np.array([1.0, 3.0]),
        ForceOptions(goal_epsilon=1.0),
    )
    w = np.array([1 / 2.0, 1 / 4.0])
    dtheta = 2 * np.pi - 6.0
    expected = (w[0] * np.array([2, 0, 0]) + w[1] * np.array([0, 0, dtheta])) / w.sum()
    np.testing.assert_allclose(f.fa, expected, atol=1e-12)
    np.testing.assert_allclose(f.fu, [0.4, 0, 0], atol=1e-12)  # tangent displacement from q_before
    np.testing.assert_allclose(f.fr, 0.5 * f.fu + 0.5 * f.fa, atol=1e-12)


def test_force_options_are_validated():
    with pytest.raises(ValueError, match="alpha"):
        ForceOptions(alpha=1.5)
    with pytest.raises(ValueError, match="neighbours"):
        ForceOptions(neighbours=0)


def test_fa_of_a_problem_x100_is_the_same_in_normalised_units():
    metre, centimetre = ForceOptions.at_scale(1.3), ForceOptions.at_scale(130.0)
    assert metre.goal_epsilon == pytest.approx(0.05 * 1.3)
    assert centimetre.goal_epsilon == pytest.approx(100 * metre.goal_epsilon)
    assert ForceOptions.at_scale(130.0, goal_epsilon=2.0, alpha=0.3) == ForceOptions(
        alpha=0.3, goal_epsilon=2.0
    )  # values given are absolute
    space = space_of("translation2d")
    big = ConfigurationSpace(space.model, -500 * np.ones(2), 500 * np.ones(2), 50.0)
    nodes = np.array([[1.0, 0.0], [0.0, 2.0], [-1.0, -1.0]])
    collisions, goal = np.array([0, 2, 1]), np.array([0.1, 0.5, 2.0])
    q_user, q_before = np.array([0.2, 0.1]), np.array([0.0, 0.1])
    f1 = compute_forces(space, q_user, q_before, nodes, collisions, goal, metre)
    f100 = compute_forces(
        big, 100 * q_user, 100 * q_before, 100 * nodes, collisions, 100 * goal, centimetre
    )
    np.testing.assert_allclose(f100.fa, 100 * f1.fa, rtol=1e-12)
    np.testing.assert_allclose(f100.fr, 100 * f1.fr, rtol=1e-12)
    # with the former absolute ε_d the copy's weights would differ (nearer nodes pull harder)
    f_abs = compute_forces(
        big, 100 * q_user, 100 * q_before, 100 * nodes, collisions, 100 * goal, metre
    )
    assert not np.allclose(f_abs.fa, 100 * f1.fa, rtol=1e-3)
    with pytest.raises(ValueError, match="scale must be > 0"):
        ForceOptions.at_scale(float("nan"))
