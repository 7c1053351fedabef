import numpy as np
import pinocchio as pin
import pytest

from hpp_irrt.devices import DeviceError
from hpp_irrt.devices.rate_integrator import RateIntegrator, axis_matrix

from .conftest import se3, space_of


def test_integrates_a_constant_velocity(ff):
    rate = RateIntegrator(ff, se3([0, 0, 0]), stale_after=None)
    rate.update(0.0)
    rate.command(np.array([0.1, -0.2, 0.05, 0, 0, 0]), 0.0)
    for t in np.arange(0.01, 2.0001, 0.01):
        q = rate.update(t)
    np.testing.assert_allclose(q[:3], [0.2, -0.4, 0.1], atol=1e-9)
    np.testing.assert_allclose(q[3:], [0, 0, 0, 1], atol=1e-12)


def test_rotation_in_world_and_body_frames(ff):
    q0 = se3([0, 0, 0], [np.pi / 2, 0, 0])  # rolled 90°: body z is world -y
    yaw = np.array([0, 0, 0, 0, 0, 0.5])
    for world in (True, False):
        rate = RateIntegrator(ff, q0, stale_after=None, world_rotations=world)
        rate.update(0.0)
        rate.command(yaw, 0.0)
        for t in np.linspace(0.1, 2.0, 20):  # many steps: exact either way
            q = rate.update(t)
        R0 = pin.rpy.rpyToMatrix(np.pi / 2, 0, 0)
        Rz = pin.rpy.rpyToMatrix(0, 0, 1.0)
        expected = Rz @ R0 if world else R0 @ Rz
        R = pin.Quaternion(q[3:]).toRotationMatrix()
        np.testing.assert_allclose(R, expected, atol=1e-9)
        assert np.linalg.norm(q[3:]) == pytest.approx(1.0, abs=1e-12)


def test_translation_is_clamped_to_the_bounds(ff):
    rate = RateIntegrator(ff, se3([0.9, 0, 0]), stale_after=None)
    rate.update(0.0)
    rate.command(np.array([1.0, 0.1, 0, 0, 0, 0]), 0.0)
    q = rate.update(1.0)
    assert q[0] == 1.0 and q[1] == pytest.approx(0.1)
    rate.command(np.array([-0.5, 0, 0, 0, 0, 0]), 1.0)  # comes back at once
    assert rate.update(1.2)[0] == pytest.approx(0.9)


def test_stale_command_reads_as_zero_motion(ff):
    rate = RateIntegrator(ff, se3([0, 0, 0]), stale_after=0.25)
    rate.update(0.0)
    rate.command(np.array([0.4, 0, 0, 0, 0, 0]), 0.0)
    assert not rate.is_stale(0.2) and rate.is_stale(0.3)
    q = rate.update(0.1)
    assert q[0] == pytest.approx(0.04)
    q = rate.update(5.0)  # the key-up was lost: motion stops at 0.25 s
    assert q[0] == pytest.approx(0.1)
    np.testing.assert_array_equal(rate.velocity(5.0), np.zeros(6))
    assert rate.update(6.0)[0] == pytest.approx(0.1)
    rate.command(np.array([0.4, 0, 0, 0, 0, 0]), 6.0)  # a new command revives it
    assert rate.update(6.1)[0] == pytest.approx(0.14)


def test_a_renewed_command_keeps_moving(ff):
    rate = RateIntegrator(ff, se3([0, 0, 0]), stale_after=0.25)
    rate.update(0.0)
    for t in np.arange(0.0, 1.0, 0.1):  # heartbeats every 0.1 s
        rate.command(np.array([0, 0.2, 0, 0, 0, 0]), t)
        rate.update(t + 0.05)
    assert rate.update(1.0)[1] == pytest.approx(0.2)


def test_bad_commands_and_start(ff):
    rate = RateIntegrator(ff, se3([0, 0, 0]))
    with pytest.raises(DeviceError, match="6 values"):
        rate.command(np.zeros(3), 0.0)
    with pytest.raises(DeviceError, match="NaN"):
        rate.command(np.array([np.nan, 0, 0, 0, 0, 0]), 0.0)
    with pytest.raises(DeviceError, match="out of bounds"):
        RateIntegrator(ff, se3([3, 0, 0]))
    with pytest.raises(DeviceError, match="stale_after"):
        RateIntegrator(ff, se3([0, 0, 0]), stale_after=0.0)


def test_time_going_backwards_changes_nothing(ff):
    rate = RateIntegrator(ff, se3([0, 0, 0]), stale_after=None)
    rate.update(1.0)
    rate.command(np.array([0.1, 0, 0, 0, 0, 0]), 1.0)
    q = rate.update(2.0)
    np.testing.assert_array_equal(rate.update(1.5), q)


def test_axis_matrix_per_root_joint():
    M = axis_matrix(space_of("freeflyer"))
    np.testing.assert_array_equal(M, np.eye(6))
    M = axis_matrix(space_of("planar"))
    np.testing.assert_array_equal(M @ np.arange(1.0, 7.0), [1, 2, 6])
    M = axis_matrix(space_of("translation2d"))
    np.testing.assert_array_equal(M @ np.arange(1.0, 7.0), [1, 2])


def test_planar_rate_control():
    planar = space_of("planar")
    rate = RateIntegrator(planar, np.array([0, 0, 1.0, 0]), stale_after=None)
    rate.update(0.0)
    rate.command(axis_matrix(planar) @ np.array([0, 0, 0, 0, 0, 1.0]), 0.0)
    q = rate.update(np.pi)  # half a turn
    np.testing.assert_allclose(q, [0, 0, -1, 0], atol=1e-9)
