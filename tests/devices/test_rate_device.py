import types

import numpy as np
import pytest

from hpp_irrt.devices import DeviceError, RateDevice
from hpp_irrt.devices.rate_device import axis_index, check_speeds

from .conftest import se3, space_of


class Lever(RateDevice):
    """A one-axis lever: the state is its deflection; the counter moves when it is set."""

    def __init__(self, space, q0):
        super().__init__(space, q0, (0.5, 0.5, 0.5, 1.0, 1.0, 1.0), None, True)
        self.events, self.value, self.axes_calls = 0, 0.0, 0

    def set(self, value):
        self.events += 1
        self.value = value

    def _latest(self):
        return self.events, self.value

    def _axes(self, state):
        self.axes_calls += 1
        return np.array([state, 0, 0, 0, 0, 0], dtype=float)


def test_commands_only_when_the_counter_moves(ff):
    lever = Lever(ff, se3([0, 0, 0]))
    lever.set(1.0)
    lever.read(0.0)
    assert lever.axes_calls == 1
    for k in range(1, 11):
        lever.read(0.1 * k)
    assert lever.axes_calls == 1  # same event: the integrator keeps the last velocity
    assert lever.read(1.0) is None  # not after the last read
    np.testing.assert_allclose(lever.read(1.5).q[:3], [0.75, 0, 0], atol=1e-12)
    lever.set(-1.0)  # commanded from the next read on
    np.testing.assert_allclose(lever.read(1.9).q[:3], [0.95, 0, 0], atol=1e-12)
    np.testing.assert_allclose(lever.read(2.5).q[:3], [0.65, 0, 0], atol=1e-12)
    np.testing.assert_allclose(lever.velocity_of(0.5), [0.25, 0, 0, 0, 0, 0])


def test_start_goes_back_to_q0_and_recommands(ff):
    lever = Lever(ff, se3([0.1, 0, 0]))
    lever.set(1.0)
    lever.read(0.0)
    lever.read(1.0)
    lever.start()
    assert lever.read(0.0).q[0] == pytest.approx(0.1)
    assert lever.axes_calls == 2  # the held state is commanded again in the new run
    assert lever.read(1.0).q[0] == pytest.approx(0.6)


def test_axis_names_and_speeds_are_checked():
    assert axis_index("yaw") == 5
    with pytest.raises(DeviceError, match="unknown axis 'spin'"):
        axis_index("spin")
    with pytest.raises(DeviceError, match="one value >= 0 per axis"):
        check_speeds((1.0, -1.0, 0, 0, 0, 0))
    with pytest.raises(DeviceError, match="one value >= 0 per axis"):
        check_speeds((1.0, float("nan"), 0, 0, 0, 0))


@pytest.mark.parametrize("kind", ["keyboard", "gamepad", "spacemouse"])
def test_default_speeds_are_relative_to_the_problem_scale(kind):
    from hpp_irrt.devices import GamepadDevice, NotebookDevice, SpaceMouseDevice
    from hpp_irrt.devices.rate_device import DEFAULT_SPEEDS

    def device(problem_scale, options=None):
        space = space_of("freeflyer", bound=problem_scale)
        q0 = se3([0.0, 0.0, 0.0])
        if kind == "keyboard":
            widget = types.SimpleNamespace(held=["KeyD", "KeyQ"], pad=[0.0, 0.0], beat=0)
            return NotebookDevice(space, q0, widget, options, problem_scale=problem_scale)
        if kind == "gamepad":
            axis = types.SimpleNamespace
            pad = types.SimpleNamespace(
                axes=[axis(value=1.0), axis(value=0.0), axis(value=-1.0)],
                buttons=[],
                connected=True,
            )
            return GamepadDevice(space, q0, pad, options, problem_scale=problem_scale)
        return SpaceMouseDevice(space, q0, options, opener=object, problem_scale=problem_scale)

    state = {
        "keyboard": (frozenset({"KeyD", "KeyQ"}), np.zeros(2)),
        "gamepad": ((1.0, 0.0, -1.0), (), True),
        "spacemouse": np.array([1.0, 0.0, 0.0, 0.0, 0.0, 1.0]),
    }[kind]
    metre, centimetre = device(1.0), device(100.0)
    v1, v100 = metre.velocity_of(state), centimetre.velocity_of(state)
    assert v1[0] == pytest.approx(DEFAULT_SPEEDS[0]) and v1[5] == pytest.approx(DEFAULT_SPEEDS[5])
    np.testing.assert_allclose(v100[:3], 100 * v1[:3])  # translations: the same share of the scene
    np.testing.assert_allclose(v100[3:], v1[3:])  # rotations: rad/s, not scaled
    assert centimetre.options.speeds[:3] == pytest.approx((20.0, 20.0, 20.0))
    # speeds given are absolute, whatever the scale
    options_class = type(metre.options)
    given = device(100.0, options_class(speeds=(0.5, 0.5, 0.5, 2.0, 2.0, 2.0)))
    assert given.velocity_of(state)[0] == pytest.approx(0.5)
    with pytest.raises(DeviceError, match="problem_scale must be > 0"):
        device(0.0)
