import types

import numpy as np
import pytest

from hpp_irrt import load_problem
from hpp_irrt.devices import (
    DEVICE_KINDS,
    DeviceError,
    GamepadDevice,
    NotebookDevice,
    ReplayDevice,
    SimulatedUser,
    VirtualHapticDevice,
    check_device,
    make_device,
)

from .conftest import space_of


@pytest.fixture(scope="module")
def hole():
    return load_problem("hole")


def test_simulated_follows_the_problem_guide(hole):
    user = make_device("simulated", hole, "expert", seed=3, start_delay=0.0)
    assert isinstance(user, SimulatedUser) and user.dexterity.name == "expert"
    np.testing.assert_allclose(user.waypoints, hole.guide)
    q = user.read(0.0).q
    assert hole.space.distance(q, hole.guide[0]) < 0.01
    check_device(user, hole.space)


def test_simulated_without_guide_goes_to_the_goal(hole):
    no_guide = types.SimpleNamespace(
        name="p",
        space=hole.space,
        guide=None,
        q_start=hole.q_start,
        q_goal=hole.q_goal,
        scale=hole.scale,
    )
    user = make_device("simulated", no_guide)
    np.testing.assert_allclose(user.waypoints, [hole.q_start, hole.q_goal])
    no_goal = types.SimpleNamespace(**{**vars(no_guide), "q_goal": None})
    with pytest.raises(DeviceError, match="guide path"):
        make_device("simulated", no_goal)


def test_rate_devices_start_at_the_start(hole):
    widget = types.SimpleNamespace(held=[], pad=[0.0, 0.0], beat=0)
    device = make_device("keyboard", hole, widget=widget)
    assert isinstance(device, NotebookDevice)
    np.testing.assert_allclose(device.read(0.0).q, hole.q_start)
    pad = types.SimpleNamespace(axes=[], buttons=[], connected=False)
    assert isinstance(make_device("gamepad", hole, controller=pad), GamepadDevice)


def test_replay_and_haptic(hole, tmp_path):
    user = make_device("simulated", hole)
    for t in np.arange(0, 1, 0.1):
        user.poll(t)
    path = tmp_path / "log.npz"
    ReplayDevice.from_arrays(*user.history.arrays()).save(path)
    replay = make_device("replay", hole, file=path)
    assert len(replay) == 10
    with pytest.raises(DeviceError, match="file="):
        make_device("replay", hole)
    arm = make_device("haptic", hole, seed=1)
    assert isinstance(arm, VirtualHapticDevice) and arm.has_force_output
    hand = make_device("simulated", hole, seed=1, compliance=0.0)
    assert hole.space.distance(arm.read(2.0).q, hand.configuration_at(2.0)) < 1e-9


def test_errors(hole):
    with pytest.raises(DeviceError, match="known kinds: " + ", ".join(DEVICE_KINDS)):
        make_device("telepathy", hole)
    with pytest.raises(DeviceError, match="simulated device: .*colour"):
        make_device("simulated", hole, colour="red")
    with pytest.raises(DeviceError, match="nq = 4"):
        check_device(make_device("simulated", hole), space_of("planar"))


def test_planar_problem_guide():
    problem = load_problem("apartment_2d")
    user = make_device("simulated", problem, "novice", seed=2)
    for t in np.linspace(0, user.duration, 40):
        assert problem.space.within_bounds(user.configuration_at(t))[0]


def test_devices_get_the_problem_scale(hole):
    assert hole.scale == pytest.approx(1.095, abs=1e-3)
    user = make_device("simulated", hole, "medium")
    assert user.problem_scale == hole.scale
    assert user.speed == pytest.approx(0.15 * hole.scale)
    widget = types.SimpleNamespace(held=[], pad=[0.0, 0.0], beat=0)
    keyboard = make_device("keyboard", hole, widget=widget)
    assert keyboard.options.speeds[0] == pytest.approx(0.2 * hole.scale)
    arm = make_device("haptic", hole)
    assert arm.options.scale == pytest.approx(hole.scale)
    assert arm.dexterity is not None and arm.dexterity.name == "medium"
    # a scale given explicitly wins
    assert make_device("simulated", hole, problem_scale=2.0).speed == pytest.approx(0.3)
    # replays are recorded positions: nothing to scale
    assert make_device("replay", hole, t=[0.0], q=[hole.q_start]).dexterity is None
