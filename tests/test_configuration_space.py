import numpy as np
import pinocchio as pin
import pytest

from hpp_irrt import ConfigurationError, ConfigurationSpace, ProblemError
from hpp_irrt.model import make_root_joint


def space_of(kind: str, weight: float = 0.4) -> ConfigurationSpace:
    model = pin.Model()
    model.addJoint(0, make_root_joint(kind), pin.SE3.Identity(), "root")
    return ConfigurationSpace(model, -2 * np.ones(model.nq), 2 * np.ones(model.nq), weight)


KINDS = ["freeflyer", "planar", "translation2d"]


@pytest.mark.parametrize("kind", KINDS)
def test_vectorised_distances_equal_pinocchio_difference(kind):
    space = space_of(kind)
    Q = space.sample(np.random.default_rng(1), 60)
    D = space.metric.pairwise(Q[:7], Q)
    for i in range(7):
        for j in range(len(Q)):
            v = pin.difference(space._steer, Q[i], Q[j])
            assert D[i, j] == pytest.approx(np.linalg.norm(space.tangent_weights * v), abs=1e-6)


def test_metric_is_translation_plus_weighted_rotation_on_se3():
    space = space_of("freeflyer", weight=0.5)
    q0 = pin.SE3ToXYZQUAT(pin.SE3(np.eye(3), np.zeros(3)))
    q1 = pin.SE3ToXYZQUAT(pin.SE3(pin.rpy.rpyToMatrix(0, 0, 0.8), np.array([0.3, 0.4, 0.0])))
    assert space.distance(q0, q1) == pytest.approx(np.hypot(0.5, 0.5 * 0.8))
    # the antipodal quaternion is the same rotation: distance 0
    q2 = q1.copy()
    q2[3:] *= -1
    assert space.distances(q1, q2[None, :])[0] == pytest.approx(0.0, abs=1e-6)


def test_planar_metric_wraps_angles():
    space = space_of("planar", weight=1.0)
    a = pin.integrate(space._steer, space.neutral(), np.array([0, 0, np.pi - 0.1]))
    b = pin.integrate(space._steer, space.neutral(), np.array([0, 0, -np.pi + 0.1]))
    assert space.distance(a, b) == pytest.approx(0.2)
    assert space.distances(a, b[None, :])[0] == pytest.approx(0.2)


@pytest.mark.parametrize("kind", KINDS)
def test_batched_lie_operations_equal_single_calls(kind):
    space = space_of(kind)
    rng = np.random.default_rng(2)
    Q0, Q1 = space.sample(rng, 100), space.sample(rng, 100)
    t = rng.uniform(0, 1, 100)
    interpolated = space.interpolates(Q0, Q1, t)
    for k in range(100):
        np.testing.assert_allclose(
            interpolated[k], pin.interpolate(space._steer, Q0[k], Q1[k], t[k]), atol=1e-12
        )
    V = space.differences(Q0, Q1)
    back = space.integrates(Q0, V)
    assert max(space.distance(a, b) for a, b in zip(back, Q1, strict=True)) < 1e-9


def test_freeflyer_straight_line_translates_linearly_and_rotates_about_fixed_axis():
    space = space_of("freeflyer")
    q0 = pin.SE3ToXYZQUAT(pin.SE3(np.eye(3), np.array([0.0, 0.0, 0.0])))
    q1 = pin.SE3ToXYZQUAT(pin.SE3(pin.rpy.rpyToMatrix(0, 0, 1.2), np.array([1.0, 0.0, 0.0])))
    mid = space.interpolate(q0, q1, 0.5)
    np.testing.assert_allclose(mid[:3], [0.5, 0, 0], atol=1e-12)
    np.testing.assert_allclose(
        pin.XYZQUATToSE3(mid).rotation, pin.rpy.rpyToMatrix(0, 0, 0.6), atol=1e-12
    )


@pytest.mark.parametrize("kind", KINDS)
def test_samples_inside_bounds_and_on_the_group(kind):
    space = space_of(kind)
    Q = space.sample(np.random.default_rng(3), 500)
    assert space.within_bounds(Q).all()
    for b in space.blocks:
        if b.kind in ("so3", "so2"):
            np.testing.assert_allclose(
                np.linalg.norm(Q[:, b.iq : b.iq + b.nq], axis=1), 1.0, atol=1e-12
            )
    same = space.sample(np.random.default_rng(3), 500)
    np.testing.assert_array_equal(Q, same)


def test_uniform_rotations():
    space = space_of("freeflyer")
    Q = space.sample(np.random.default_rng(4), 20000)
    # Haar measure: the rotation angle θ has density (1 - cos θ)/π, mean π/2 + 2/π
    theta = 2 * np.arccos(np.minimum(np.abs(Q[:, 6]), 1))
    assert theta.mean() == pytest.approx(np.pi / 2 + 2 / np.pi, abs=0.02)


def test_check_configuration_errors_and_normalisation():
    space = space_of("freeflyer")
    with pytest.raises(ConfigurationError, match="expected 7 values, got 6"):
        space.check([0, 0, 0, 0, 0, 1], "start")
    with pytest.raises(ConfigurationError, match="NaN"):
        space.check([0, 0, np.nan, 0, 0, 0, 1], "start")
    with pytest.raises(ConfigurationError, match="norm 2, not 1"):
        space.check([0, 0, 0, 0, 0, 0, 2], "goal")
    with pytest.raises(ConfigurationError, match="coordinate 1 = 3 is out of bounds"):
        space.check([0, 3, 0, 0, 0, 0, 1], "goal")
    q = space.check([0, 0, 0, 0.7071, 0, 0, 0.7071], "start")
    assert np.linalg.norm(q[3:]) == pytest.approx(1.0, abs=1e-15)


def test_inverted_bounds():
    model = pin.Model()
    model.addJoint(0, make_root_joint("planar"), pin.SE3.Identity(), "root")
    with pytest.raises(ProblemError, match="inverted bounds on coordinate 0"):
        ConfigurationSpace(model, np.array([1.0, 0, 0, 0]), np.array([0.0, 1, 0, 0]), 1.0)
