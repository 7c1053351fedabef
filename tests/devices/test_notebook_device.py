import importlib.util
import subprocess
import sys
import threading
import time
import types

import numpy as np
import pytest

from hpp_irrt.devices import DeviceError, DeviceUnavailable, notebook_device
from hpp_irrt.devices.notebook_device import NotebookDevice, NotebookOptions

from .conftest import se3, space_of

HAS_ANYWIDGET = importlib.util.find_spec("anywidget") is not None
HAS_TRAITLETS = importlib.util.find_spec("traitlets") is not None


def plain_widget():
    return types.SimpleNamespace(held=[], pad=[0.0, 0.0], beat=0)


def test_keys_move_the_robot_and_stale_stops_it(ff):
    widget = plain_widget()
    device = NotebookDevice(ff, se3([0, 0, 0]), widget)  # polled: no observe()
    assert device.in_process and not device.has_force_output
    device.read(0.0)
    widget.held = ["KeyD", "KeyR"]  # +x and +z
    for k in range(1, 11):  # heartbeats every 0.1 s keep it moving for 1 s
        widget.beat = k
        device.read(0.1 * k - 0.05)
    q = device.read(1.0).q
    np.testing.assert_allclose(q[:3], [0.19, 0.0, 0.19], atol=1e-9)  # moving from 0.05 s
    # the tab is closed: no more heartbeats; motion stops 0.25 s after the last (0.95 s)
    q = device.read(5.0).q
    np.testing.assert_allclose(q[:3], [0.23, 0.0, 0.23], atol=1e-9)
    assert device.read(5.0) is None  # nothing new at the same time


def test_pad_slow_mode_and_rotation_keys(ff):
    widget = plain_widget()
    device = NotebookDevice(ff, se3([0, 0, 0]), widget, NotebookOptions(stale_after=None))
    device.read(0.0)
    widget.pad = [0.5, -1.0]
    device.read(0.001)
    np.testing.assert_allclose(device.read(1.001).q[:2], [0.1, -0.2], atol=1e-12)
    np.testing.assert_allclose(
        device.velocity_for(frozenset({"KeyW", "ArrowUp", "ShiftLeft"}), np.zeros(2)),
        [0, 0.25 * 0.2, 0, 0, 0, 0],  # two keys on one axis clip at 1, Shift: ×0.25
    )
    np.testing.assert_allclose(
        device.velocity_for(frozenset({"KeyQ", "KeyI", "KeyJ"}), np.zeros(2)), [0, 0, 0, -1, 1, 1]
    )
    assert not device.velocity_for(frozenset({"KeyZ"}), np.zeros(2)).any()  # unbound


def test_planar_keyboard():
    planar = space_of("planar")
    widget = plain_widget()
    device = NotebookDevice(
        planar, np.array([0, 0, 1.0, 0]), widget, NotebookOptions(stale_after=None)
    )
    np.testing.assert_allclose(
        device.velocity_for(frozenset({"KeyQ", "KeyR", "KeyD"}), np.zeros(2)), [0.2, 0, 1.0]
    )


def test_malformed_pad_is_rejected(ff):
    widget = plain_widget()
    device = NotebookDevice(ff, se3([0, 0, 0]), widget, NotebookOptions(stale_after=None))
    device.read(0.0)
    widget.pad = [float("nan"), 1.0]
    device.read(0.1)
    q = device.read(1.0).q
    np.testing.assert_allclose(q[:3], 0.0)
    assert device.rejected == 1


def test_bad_options():
    with pytest.raises(DeviceError, match="unknown axis 'w'"):
        NotebookOptions(bindings=(("KeyW", "w", 1.0),))
    with pytest.raises(DeviceError, match="speeds"):
        NotebookOptions(speeds=(1.0,))


def drive_from_thread(widget, setter, stop):
    """Hold W with heartbeats from another thread, like widget messages on a subshell."""
    setter(widget, "held", ["KeyW"])
    beat = 0
    while not stop.is_set():
        beat += 1
        setter(widget, "beat", beat)
        time.sleep(0.002)
    setter(widget, "held", [])


def run_threaded(device, widget, setter):
    stop = threading.Event()
    thread = threading.Thread(target=drive_from_thread, args=(widget, setter, stop))
    t0 = time.monotonic()
    device.read(0.0)
    thread.start()
    try:
        deadline = t0 + 5.0
        while time.monotonic() < deadline:
            q = device.read(time.monotonic() - t0).q
            if q[1] > 0.02:
                break
            time.sleep(0.001)
    finally:
        stop.set()
        thread.join()
    assert q[1] > 0.02 and abs(q[0]) < 1e-12 and abs(q[2]) < 1e-12
    # after the key-up (from the other thread) the robot stops
    time.sleep(0.01)
    t = time.monotonic() - t0
    y = device.read(t).q[1]
    assert device.read(t + 1.0).q[1] == pytest.approx(y)


def traitlets_widget():
    """An object with the JoystickWidget's traits (observable, no browser)."""
    import traitlets

    class Fake(traitlets.HasTraits):
        held = traitlets.List(traitlets.Unicode())
        pad = traitlets.List(traitlets.Float(), default_value=[0.0, 0.0])
        beat = traitlets.Int(0)
        stamp = traitlets.List(traitlets.Float(), default_value=[0.0, 0.0])
        ack = traitlets.Int(0)

    return Fake()


@pytest.mark.skipif(not HAS_TRAITLETS, reason="traitlets not installed")
def test_traitlets_widget_driven_from_another_thread(ff):
    widget = traitlets_widget()
    device = NotebookDevice(ff, se3([0, 0, 0]), widget)
    run_threaded(device, widget, setattr)
    device.close()
    widget.held = ["KeyD"]  # no longer observed
    assert device._events == device._seen


@pytest.mark.skipif(not HAS_ANYWIDGET, reason="anywidget not installed")
def test_joystick_widget_driven_from_another_thread(ff):
    device = NotebookDevice(ff, se3([0, 0, 0]))  # creates the JoystickWidget
    widget = device.widget
    assert type(widget).__name__ == "JoystickWidget"
    assert widget.trait_metadata("held", "sync")
    assert "keys" not in type(widget).class_own_traits()  # ipywidgets' own `keys` is kept
    assert {"held", "pad", "beat", "beat_ms"} <= set(widget.keys)  # synchronised traits
    assert notebook_device.JOYSTICK_JS.is_file()
    assert "text/plain" in device._repr_mimebundle_() or device._repr_mimebundle_()
    run_threaded(device, widget, setattr)


def test_missing_anywidget_gives_the_install_hint(ff, monkeypatch):
    monkeypatch.setitem(sys.modules, "anywidget", None)
    notebook_device._joystick_widget_class.cache_clear()
    try:
        with pytest.raises(DeviceUnavailable, match=r'pip install "hpp-irrt\[notebooks\]"'):
            NotebookDevice(ff, se3([0, 0, 0]))
        with pytest.raises(DeviceUnavailable, match="anywidget"):
            notebook_device.JoystickWidget  # noqa: B018
    finally:
        notebook_device._joystick_widget_class.cache_clear()


def test_importing_devices_needs_no_optional_dependency():
    code = (
        "import sys, hpp_irrt.devices\n"
        "import hpp_irrt.devices.notebook_device, hpp_irrt.devices.gamepad_device\n"
        "import hpp_irrt.devices.spacemouse_device\n"
        "optional = ('anywidget', 'ipywidgets', 'pyspacemouse', 'easyhid')\n"
        "bad = [m for m in optional if m in sys.modules]\n"
        "assert not bad, bad\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)


def test_start_begins_a_new_run_at_q0(ff):
    widget = plain_widget()
    device = NotebookDevice(ff, se3([0, 0, 0]), widget, NotebookOptions(stale_after=None))
    widget.held = ["KeyD"]
    device.read(0.0)
    assert device.read(1.0).q[0] == pytest.approx(0.2)
    device.start()  # a second session: its loop time starts at 0 again
    assert device.read(0.0).q[0] == 0.0
    assert device.read(0.5).q[0] == pytest.approx(0.1)  # the key still held is commanded


@pytest.mark.skipif(not HAS_TRAITLETS, reason="traitlets not installed")
def test_each_message_is_acknowledged_and_input_delays_are_logged(ff):
    widget = traitlets_widget()
    device = NotebookDevice(ff, se3([0, 0, 0]), widget)
    device.read(0.0)
    pressed = time.time() - 0.030  # the browser's key-down, 30 ms ago
    with widget.hold_trait_notifications():  # one message: the keys and their stamp
        widget.held = ["KeyW"]
        widget.stamp = [1.0, 1.0, 1e3 * pressed]
    assert widget.ack == 1
    time.sleep(0.01)
    device.read(0.5)  # the sample that applies the key
    assert device.input_latency()["events"] == 1
    with widget.hold_trait_notifications():  # a heartbeat: acknowledged, not an input delay
        widget.beat = 1
        widget.stamp = [2.0, 0.0, 1e3 * pressed]  # (still lists the key-down: logged once)
    assert device.read(0.6).q[1] > 0
    assert widget.ack == 2
    stats = device.input_latency()
    assert stats["events"] == 1
    assert 30 <= stats["to_kernel_p50_ms"] < stats["to_sample_p50_ms"] < 1000
