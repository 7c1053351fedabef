import numpy as np
import pytest

from hpp_irrt.devices import DeviceError, RateDevice
from hpp_irrt.devices.rate_device import axis_index, check_speeds

from .conftest import se3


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
