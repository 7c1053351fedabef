import importlib.util
import sys
import threading
import types

import numpy as np
import pytest

from hpp_irrt.devices import DeviceDisconnected, DeviceError, DeviceUnavailable
from hpp_irrt.devices.gamepad_device import GamepadDevice, GamepadOptions

from .conftest import se3

HAS_IPYWIDGETS = importlib.util.find_spec("ipywidgets") is not None


def fake_controller(n_axes=4, n_buttons=8):
    return types.SimpleNamespace(
        axes=[types.SimpleNamespace(value=0.0) for _ in range(n_axes)],
        buttons=[types.SimpleNamespace(value=0.0) for _ in range(n_buttons)],
        connected=True,
    )


def test_gamepad_axes_and_buttons(ff):
    pad = fake_controller()
    device = GamepadDevice(ff, se3([0, 0, 0]), pad, GamepadOptions(stale_after=None))
    device.read(0.0)
    pad.axes[0].value = 1.0  # left stick right: +x
    pad.axes[1].value = -0.55  # left stick up (browser y down): +y, half after the dead zone
    pad.axes[3].value = 0.05  # within the dead zone
    pad.buttons[7].value = 1.0  # right trigger: +pitch
    device.read(0.5)
    q = device.read(1.5).q
    np.testing.assert_allclose(q[:3], [0.2, 0.1, 0.0], atol=1e-12)
    np.testing.assert_allclose(device.axes_command((0, 0, 0.5, 0), ()), [0, 0, 0, 0, 0, -4 / 9])


def test_gamepad_disconnect_raises(ff):
    pad = fake_controller()
    pad.connected = False
    device = GamepadDevice(ff, se3([0, 0, 0]), pad)
    assert device.read(0.0) is not None  # not connected yet (no button pressed): holds q0
    pad.connected = True
    device.read(0.1)
    pad.connected = False
    with pytest.raises(DeviceDisconnected, match="gamepad"):
        device.read(0.2)


@pytest.mark.skipif(not HAS_IPYWIDGETS, reason="ipywidgets not installed")
def test_ipywidgets_controller_from_another_thread(ff):
    import ipywidgets

    controller = ipywidgets.Controller(index=0)
    device = GamepadDevice(ff, se3([0, 0, 0]), controller, GamepadOptions(stale_after=None))
    device.read(0.0)
    axes = tuple(ipywidgets.widgets.widget_controller.Axis() for _ in range(4))

    def connect():  # what the comm thread does when the browser reports the pad
        controller.set_trait("axes", axes)
        controller.set_trait("connected", True)
        axes[0].set_trait("value", 1.0)

    thread = threading.Thread(target=connect)
    thread.start()
    thread.join()
    device.read(1.0)
    np.testing.assert_allclose(device.read(2.0).q[:3], [0.2, 0, 0], atol=1e-12)
    controller.set_trait("connected", False)
    with pytest.raises(DeviceDisconnected):
        device.read(3.0)
    device.close()


def test_missing_ipywidgets_gives_the_install_hint(ff, monkeypatch):
    monkeypatch.setitem(sys.modules, "ipywidgets", None)
    with pytest.raises(DeviceUnavailable, match=r"gamepad needs ipywidgets.*hpp-irrt\[notebooks\]"):
        GamepadDevice(ff, se3([0, 0, 0]))


def test_bad_options():
    with pytest.raises(DeviceError, match="deadzone"):
        GamepadOptions(deadzone=1.5)
    with pytest.raises(DeviceError, match="unknown axis 'w'"):
        GamepadOptions(axes=((0, "w", 1.0),))
