import numpy as np
import pinocchio as pin
import pytest

from hpp_irrt.devices import DeviceError
from hpp_irrt.devices.haptic_device import HapticDevice, HapticOptions, VirtualHapticDevice
from hpp_irrt.devices.simulated_user import SimulatedUser

from .conftest import se3, space_of

ROTATED = pin.SE3(pin.rpy.rpyToMatrix(0, 0, np.pi / 2), np.array([0.1, 0.0, 0.0]))


def test_renders_a_saturated_force_along_fa(ff):
    device = VirtualHapticDevice(ff, lambda t: se3([0, 0, 0]), HapticOptions(force_amplitude=2.0))
    device.read(0.0)
    device.send_force(np.array([0.3, 0.0, 0.4, 0.5, 0.0, 0.0]))  # far: saturated at F
    np.testing.assert_allclose(device.last_force, [1.2, 0.0, 1.6])
    device.send_force(np.array([0.0, 0.01, 0.0, 0.0, 0.0, 0.0]))  # within ε = 5 cm: a spring
    np.testing.assert_allclose(device.last_force, [0.0, 2.0 * 0.01 / 0.05, 0.0])
    device.send_force(np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0]))  # rotation only: nothing
    np.testing.assert_allclose(device.last_force, 0.0)
    t, F = device.force_array()
    assert F.shape == (3, 3)


def test_force_is_clipped_and_expressed_in_the_workspace_frame(ff):
    options = HapticOptions(offset=ROTATED, force_amplitude=5.0, max_force=3.0)
    device = VirtualHapticDevice(ff, lambda t: se3([0, 0, 0]), options)
    device.send_force(np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]))
    # world +x is the workspace's -y (workspace rotated +90° about z), clipped to 3 N
    np.testing.assert_allclose(device.last_force, [0.0, -3.0, 0.0], atol=1e-12)
    device.close()
    np.testing.assert_allclose(device.forces[-1][1], 0.0)


def test_pose_mapping_round_trip(ff):
    options = HapticOptions(scale=2.0, offset=ROTATED)
    user = SimulatedUser(
        ff, np.array([se3([-0.5, 0.2, 0.1]), se3([0.4, -0.3, 0.2], [0.5, -0.2, 1.0])])
    )
    device = VirtualHapticDevice(ff, user.configuration_at, options)
    for t in np.linspace(0, user.duration, 30):
        q = device.read(t).q
        assert ff.distance(q, user.configuration_at(t)) < 1e-9
    # the scale acts in the workspace: a handle 0.1 m along workspace x moves the robot
    # 0.2 m along world y (the workspace is rotated by 90°)
    q = device.pose_to_configuration(np.array([0.1, 0.0, 0.0]))
    np.testing.assert_allclose(q[:3], [0.1, 0.2, 0.0], atol=1e-12)
    R = pin.Quaternion(q[3:]).toRotationMatrix()
    np.testing.assert_allclose(R, ROTATED.rotation, atol=1e-12)  # rotation of the offset


def test_pose_mapping_planar_and_clamp():
    planar = space_of("planar")
    device = VirtualHapticDevice(planar, lambda t: np.array([0.2, -0.1, np.cos(0.7), np.sin(0.7)]))
    q = device.read(0.0).q
    np.testing.assert_allclose(q, [0.2, -0.1, np.cos(0.7), np.sin(0.7)], atol=1e-12)
    pose = pin.SE3(pin.rpy.rpyToMatrix(0.0, 0.0, -2.0), np.array([3.0, 0.5, 0.4]))
    q = device.pose_to_configuration(pose)
    np.testing.assert_allclose(q, [1.0, 0.5, np.cos(-2.0), np.sin(-2.0)], atol=1e-12)


def test_compliant_grip_yields_along_the_force(ff):
    device = VirtualHapticDevice(ff, lambda t: se3([0, 0, 0]), hand_stiffness=100.0)
    device.read(0.0)
    device.send_force(np.array([0.0, 0.0, 1.0, 0, 0, 0]))
    q = device.read(0.01).q
    np.testing.assert_allclose(q[:3], [0.0, 0.0, 0.01], atol=1e-12)  # 1 N / 100 N/m


def test_a_real_sdk_needs_only_two_methods(ff):
    class FakeArm(HapticDevice):
        def __init__(self, space):
            super().__init__(space)
            self.sent = []
            self.stamp = 0.0

        def read_pose(self):
            return self.stamp, np.array([0.1, 0.2, 0.3])

        def apply_force(self, force):
            self.sent.append(force)

    arm = FakeArm(ff)
    assert arm.has_force_output and not arm.in_process
    assert arm.read(0.0) is not None
    assert arm.read(0.001) is None  # same device timestamp: nothing new
    arm.stamp = 0.002
    np.testing.assert_allclose(arm.read(0.002).q, se3([0.1, 0.2, 0.3]))
    arm.send_force(np.ones(6))
    assert len(arm.sent) == 1 and np.linalg.norm(arm.sent[0]) == pytest.approx(1.0)
    with pytest.raises(TypeError):
        HapticDevice(ff)  # abstract


def test_bad_options(ff):
    with pytest.raises(DeviceError, match="scale"):
        HapticOptions(scale=0.0)
    with pytest.raises(DeviceError, match="hand_stiffness"):
        VirtualHapticDevice(ff, lambda t: se3([0, 0, 0]), hand_stiffness=-1.0)
    device = VirtualHapticDevice(ff, lambda t: se3([0, 0, 0]))
    with pytest.raises(DeviceError, match="6 values"):
        device.send_force(np.zeros(3))


def test_workspace_and_saturation_follow_the_problem_scale():
    hand = se3([0.0, 0.0, 0.0])
    metre = VirtualHapticDevice(space_of("freeflyer"), lambda t: hand)
    centimetre = VirtualHapticDevice(
        space_of("freeflyer", 100.0), lambda t: hand, problem_scale=100
    )
    assert (metre.options.scale, metre.options.saturation_distance) == (1.0, 0.05)
    assert centimetre.options.scale == 100.0
    assert centimetre.options.saturation_distance == pytest.approx(5.0)
    # a handle 0.1 m along x moves the robot 0.1 scale: 10 cm on the centimetre problem
    pose = pin.SE3(pin.rpy.rpyToMatrix(0.2, 0.0, 0.4), np.array([0.1, -0.05, 0.02]))
    q1, q100 = metre.pose_to_configuration(pose), centimetre.pose_to_configuration(pose)
    np.testing.assert_allclose(q100[:3], 100 * q1[:3], atol=1e-12)
    np.testing.assert_allclose(q100[3:], q1[3:], atol=1e-12)
    # the same force for the same normalised Fa (the spring region included)
    for fa in ([0.02, 0.0, 0.01, 0, 0, 0], [0.3, -0.2, 0.0, 0, 0, 0]):
        fa = np.array(fa)
        np.testing.assert_allclose(
            centimetre.workspace_force(100 * fa), metre.workspace_force(fa), rtol=1e-12
        )
    # values given are absolute
    given = HapticOptions(scale=2.0, saturation_distance=0.5)
    device = VirtualHapticDevice(
        space_of("freeflyer", 100.0), lambda t: hand, given, problem_scale=100
    )
    assert (device.options.scale, device.options.saturation_distance) == (2.0, 0.5)
    with pytest.raises(DeviceError, match="saturation_distance must be > 0"):
        HapticOptions(saturation_distance=0.0)
    with pytest.raises(DeviceError, match="problem_scale"):
        VirtualHapticDevice(space_of("freeflyer"), lambda t: hand, problem_scale=-1.0)
