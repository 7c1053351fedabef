import importlib.util
import sys
import threading
import time
import types

import numpy as np
import pytest

from hpp_irrt.devices import DeviceDisconnected, DeviceError, DeviceUnavailable
from hpp_irrt.devices.rate_integrator import deadzone
from hpp_irrt.devices.spacemouse_device import SpaceMouseDevice, SpaceMouseOptions

from .conftest import se3


class FakeMouse:
    """A non-blocking HID device: returns the current state; fails after ``fail_after`` reads."""

    def __init__(self, fail_after=None):
        self.state = types.SimpleNamespace(t=0.0, x=0.0, y=0.0, z=0.0, roll=0.0, pitch=0.0, yaw=0.0)
        self.reads = 0
        self.fail_after = fail_after
        self.closed = False
        self.lock = threading.Lock()

    def push(self, **axes):
        with self.lock:
            values = {**vars(self.state), **axes, "t": time.monotonic()}
            self.state = types.SimpleNamespace(**values)

    def read(self):
        self.reads += 1
        if self.fail_after is not None and self.reads > self.fail_after:
            raise OSError("read error: device unplugged")
        with self.lock:
            return self.state

    def close(self):
        self.closed = True


def wait_for(condition, timeout=2.0):
    end = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > end:
            raise AssertionError("timed out")
        time.sleep(0.001)


def push(device, mouse, **axes):
    """Move the fake cap and wait until the reader thread has seen it."""
    before = device.reports
    mouse.push(**axes)
    wait_for(lambda: device.reports > before)


def test_deadzone_is_continuous_and_reaches_full_scale():
    a = np.array([0.0, 0.04, -0.05, 0.525, -1.0, 2.0])
    np.testing.assert_allclose(deadzone(a, 0.05), [0, 0, 0, 0.5, -1.0, 1.0])


def test_reader_thread_drives_the_configuration(ff):
    mouse = FakeMouse()
    device = SpaceMouseDevice(
        ff, se3([0, 0, 0]), SpaceMouseOptions(stale_after=None), opener=lambda: mouse
    )
    device.start()
    try:
        assert device.read(0.0).q[0] == 0.0
        push(device, mouse, x=1.0, z=0.03)  # z within the dead zone
        device.read(1.0)  # the command starts at the read that sees it
        q = device.read(2.0).q
        np.testing.assert_allclose(q[:3], [0.2, 0.0, 0.0], atol=1e-12)
        assert device.read(2.0) is None  # nothing new at the same time
        push(device, mouse, x=0.0, yaw=-0.525)
        device.read(3.0)  # x held until the read that saw the release
        q = device.read(4.0).q
        np.testing.assert_allclose(q[:3], [0.4, 0.0, 0.0], atol=1e-12)
        assert 2 * np.arctan2(q[5], q[6]) == pytest.approx(-0.5)  # 0.5 rad/s for 1 s
    finally:
        device.close()
    assert mouse.closed


def test_stale_reports_stop_the_motion(ff):
    mouse = FakeMouse()
    device = SpaceMouseDevice(
        ff, se3([0, 0, 0]), SpaceMouseOptions(stale_after=0.5), opener=lambda: mouse
    )
    device.start()
    try:
        device.read(0.0)
        push(device, mouse, y=1.0)
        device.read(1.0)
        assert device.read(10.0).q[1] == pytest.approx(0.1)  # 0.2 m/s for 0.5 s only
    finally:
        device.close()


def test_unplugged_device_raises_disconnected(ff):
    mouse = FakeMouse(fail_after=5)
    device = SpaceMouseDevice(ff, se3([0, 0, 0]), opener=lambda: mouse)
    device.start()
    try:
        wait_for(lambda: device._thread is not None and not device._thread.is_alive())
        with pytest.raises(DeviceDisconnected, match="unplugged"):
            device.read(0.1)
    finally:
        device.close()


def test_missing_pyspacemouse_gives_the_install_hint(ff, monkeypatch):
    monkeypatch.setitem(sys.modules, "pyspacemouse", None)  # import raises ImportError
    with pytest.raises(DeviceUnavailable, match=r'pip install "hpp-irrt\[spacemouse\]"'):
        SpaceMouseDevice(ff, se3([0, 0, 0]))


@pytest.mark.parametrize(
    "error, match",
    [
        (RuntimeError("HID API is probably not installed. See ..."), "libhidapi-dev"),
        (RuntimeError("No connected or supported devices found."), "no SpaceMouse found"),
        (RuntimeError("Failed to open device"), "permission denied on /dev/hidraw"),
        (PermissionError(13, "Permission denied"), "udev rule"),
        (ValueError("Unknown device: 'Foo'"), "Unknown device"),
    ],
)
def test_open_errors_are_explained(ff, monkeypatch, error, match):
    def fail(**kwargs):
        raise error

    fake = types.SimpleNamespace(open=fail, AxisConvention=object)
    monkeypatch.setitem(sys.modules, "pyspacemouse", fake)
    device = SpaceMouseDevice(ff, se3([0, 0, 0]))
    with pytest.raises(DeviceError, match=match) as info:
        device.start()
    assert isinstance(info.value, DeviceUnavailable) == (not isinstance(error, ValueError))


def test_options_are_passed_to_pyspacemouse(ff, monkeypatch):
    calls = []
    mouse = FakeMouse()

    def open_(**kwargs):
        calls.append(kwargs)
        return mouse

    monkeypatch.setitem(
        sys.modules, "pyspacemouse", types.SimpleNamespace(open=open_, AxisConvention=object)
    )
    device = SpaceMouseDevice(ff, se3([0, 0, 0]), SpaceMouseOptions(device="SpaceNavigator"))
    device.start()
    device.close()
    assert calls == [{"device_index": 0, "device": "SpaceNavigator", "axis_convention": "hid_z_up"}]


@pytest.mark.skipif(
    importlib.util.find_spec("pyspacemouse") is None, reason="pyspacemouse not installed"
)
def test_real_pyspacemouse_without_hardware_is_unavailable(ff):
    device = SpaceMouseDevice(ff, se3([0, 0, 0]))
    try:
        device.start()
    except DeviceUnavailable as exc:
        assert "hidapi" in str(exc) or "no SpaceMouse" in str(exc) or "permission" in str(exc)
    else:  # pragma: no cover - a SpaceMouse is plugged in
        device.close()
        pytest.skip("a SpaceMouse is connected")


def test_bad_options():
    with pytest.raises(DeviceError, match="deadzone"):
        SpaceMouseOptions(deadzone=1.0)
    with pytest.raises(DeviceError, match="speeds need one value >= 0 per axis"):
        SpaceMouseOptions(speeds=(1.0, 1.0))
    with pytest.raises(DeviceError, match="signs need one value per axis"):
        SpaceMouseOptions(signs=(1.0, 1.0))


class PicklableOpener:
    def __call__(self):
        return FakeMouse()


def test_pickles_before_start_for_the_device_process(ff):
    import pickle

    device = SpaceMouseDevice(ff, se3([0.1, 0, 0]), opener=PicklableOpener())
    copy = pickle.loads(pickle.dumps(device))
    copy.start()
    try:
        np.testing.assert_allclose(copy.read(0.0).q, se3([0.1, 0, 0]))
        with pytest.raises(DeviceError, match="started"):
            pickle.dumps(copy)
    finally:
        copy.close()
