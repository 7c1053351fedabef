"""Keyboard and on-screen joystick in Jupyter: an anywidget pad, a rate device.

Each held key adds ±1 on its generic axis (:data:`DEFAULT_BINDINGS`: D/A or →/← for x,
W/S or ↑/↓ for y, R/F or PageUp/PageDown for z, J/L roll, I/K pitch, Q/E yaw), the pad adds
its deflection on x and y; each axis is clipped to [-1, 1]; Shift multiplies the speeds by
``slow_factor``; the velocity follows :mod:`~hpp_irrt.devices.rate_device`. Keys are
identified by ``KeyboardEvent.code`` (a physical position: WASD is where it is on a QWERTY
keyboard whatever the layout). The widget (:class:`JoystickWidget`, JavaScript in
``joystick.js``, events throttled per animation frame) sends the held keys as a set, its pad
deflection, and a heartbeat every 100 ms while anything is held: a command not renewed for
``stale_after`` (0.25 s) reads as zero velocity, which stops the robot when the tab is
closed or hidden or a key-up is lost.

Threads
    With JupyterLab's defaults, widget messages are handled by the kernel's main thread when
    it is idle: a cell that blocks (``session.run``) holds them back until it ends, so sessions
    run in the background (``session.start``) and the cell returns. (With "Kernel comms over
    subshells" turned on, JupyterLab ≥ 4.4 with ipykernel ≥ 7 handles them on a subshell
    thread even while a cell runs.) Trait observers copy the widget's state into the device
    under a lock, and ``read`` (the device loop's thread) takes a consistent snapshot. An
    object without ``observe`` (a plain object with the same attributes, in tests) is polled
    at each ``read`` instead. The device lives in the kernel's process (``in_process = True``).

Is my input getting through?
    Every message the widget sends carries a stamp (a sequence number, whether it is input
    or a heartbeat, and the browser's times of the input events not acknowledged yet); the
    kernel acknowledges each one (``ack``). The widget shows the round trip, and warns — "not
    reaching Python" — when a message stays unacknowledged for ``warn_after_ms`` (a cell
    blocking the kernel, a dead kernel). While a message is on its way the widget framework
    merges the next changes into one, so a key-up waits for the acknowledgement of its
    key-down: a quick tap is never lost (it lasts one round trip at least). The device keeps,
    per input event, the time to reach the kernel and to the first device sample that used
    it (:meth:`NotebookDevice.input_latency`; one-way times need the browser and the kernel
    on one machine, one clock).

anywidget is optional (``pip install "hpp-irrt[notebooks]"``): it is imported when a widget
is created, never when this module is.
"""

from __future__ import annotations

import contextlib
import functools
import logging
import threading
import time
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..spaces.configuration_space import ConfigurationSpace
from .base import DeviceSample
from .errors import DeviceError, import_optional
from .rate_device import RateDevice, axis_index, check_speeds
from .rate_integrator import AXES

log = logging.getLogger(__name__)

INSTALL_HINT = 'pip install "hpp-irrt[notebooks]"'
JOYSTICK_JS = Path(__file__).with_name("joystick.js")

#: (KeyboardEvent.code, axis, sign) of the keyboard.
DEFAULT_BINDINGS: tuple[tuple[str, str, float], ...] = (
    ("KeyD", "x", 1.0),
    ("KeyA", "x", -1.0),
    ("ArrowRight", "x", 1.0),
    ("ArrowLeft", "x", -1.0),
    ("KeyW", "y", 1.0),
    ("KeyS", "y", -1.0),
    ("ArrowUp", "y", 1.0),
    ("ArrowDown", "y", -1.0),
    ("KeyR", "z", 1.0),
    ("KeyF", "z", -1.0),
    ("PageUp", "z", 1.0),
    ("PageDown", "z", -1.0),
    ("KeyL", "roll", 1.0),
    ("KeyJ", "roll", -1.0),
    ("KeyI", "pitch", 1.0),
    ("KeyK", "pitch", -1.0),
    ("KeyQ", "yaw", 1.0),
    ("KeyE", "yaw", -1.0),
)

INSTRUCTIONS = (
    "Click here, then: W/S A/D or arrows move in y/x, R/F (PageUp/PageDown) in z, "
    "Q/E yaw, I/K pitch, J/L roll, Shift slow, Esc to leave. Drag the pad to move in x/y."
)

_CSS = """
.hpp-irrt-joystick { display: flex; gap: 12px; align-items: center; padding: 8px;
  border: 2px solid #bbb; border-radius: 8px; outline: none; user-select: none;
  max-width: 560px; font: 13px sans-serif; }
.hpp-irrt-joystick.focused { border-color: #2a7ae2; }
.hpp-irrt-joystick.blocked { border-color: #d33; }
.hpp-irrt-joystick.blocked .hpp-irrt-status { color: #b00; }
.hpp-irrt-pad { position: relative; width: 160px; height: 160px; flex: none;
  border-radius: 50%; background: #eef2f7; border: 1px solid #99a; touch-action: none;
  cursor: grab; }
.hpp-irrt-knob { position: absolute; left: 60px; top: 60px; width: 40px; height: 40px;
  border-radius: 50%; background: #2a7ae2; pointer-events: none; }
.hpp-irrt-status { margin-top: 6px; color: #555; font-family: monospace; }
"""


@functools.cache
def _joystick_widget_class() -> type:
    anywidget = import_optional("anywidget", "the notebook joystick", INSTALL_HINT)
    traitlets = import_optional("traitlets", "the notebook joystick", INSTALL_HINT)

    class JoystickWidget(anywidget.AnyWidget):
        """On-screen pad and keyboard capture (JavaScript in ``joystick.js``).

        Traits (synchronised with the browser):
            held: codes of the keys held (a set, sent sorted).
            pad: ``[x, y]`` deflection of the pad, unit disc, y up.
            beat: heartbeat counter, incremented every ``beat_ms`` while anything is held.
            beat_ms: heartbeat period, ms.
            stamp: ``[sequence number, 1 for input / 0 for a heartbeat, browser times (ms
                since the epoch) of the input events not acknowledged yet...]`` of the last
                message (the framework may merge messages: the list keeps every event).
            ack: the last sequence number the kernel received (set by the kernel).
            warn_after_ms: how long a message may stay unacknowledged before the widget
                warns that input is not reaching Python.
            instructions: the help text shown next to the pad.
        """

        _esm = JOYSTICK_JS
        _css = _CSS
        held = traitlets.List(traitlets.Unicode()).tag(sync=True)
        pad = traitlets.List(traitlets.Float(), default_value=[0.0, 0.0], minlen=2, maxlen=2).tag(
            sync=True
        )
        beat = traitlets.Int(0).tag(sync=True)
        beat_ms = traitlets.Int(100).tag(sync=True)
        stamp = traitlets.List(traitlets.Float(), default_value=[0.0, 0.0]).tag(sync=True)
        ack = traitlets.Int(0).tag(sync=True)
        warn_after_ms = traitlets.Int(1000).tag(sync=True)
        instructions = traitlets.Unicode(INSTRUCTIONS).tag(sync=True)

    JoystickWidget.__module__ = __name__
    return JoystickWidget


def __getattr__(name: str) -> Any:
    if name == "JoystickWidget":  # built on first use: importing this module needs no anywidget
        return _joystick_widget_class()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


@dataclass
class InputLatency:
    """Delays (s) of the widget's input events (key and pad changes, not heartbeats):
    browser event → kernel (``to_kernel``) and → the first device sample using it
    (``to_sample``), the last ``maxlen`` of each."""

    maxlen: int = 100_000
    to_kernel: deque[float] = field(default_factory=deque)
    to_sample: deque[float] = field(default_factory=deque)

    def __post_init__(self) -> None:
        self.to_kernel = deque(self.to_kernel, maxlen=self.maxlen)
        self.to_sample = deque(self.to_sample, maxlen=self.maxlen)

    def summary(self) -> dict[str, float | int]:
        """Counts and percentiles in ms (NaN without events)."""

        def pct(values: deque[float], p: float) -> float:
            return 1e3 * float(np.percentile(values, p)) if values else float("nan")

        return {
            "events": len(self.to_sample),
            "to_kernel_p50_ms": pct(self.to_kernel, 50),
            "to_kernel_p95_ms": pct(self.to_kernel, 95),
            "to_sample_p50_ms": pct(self.to_sample, 50),
            "to_sample_p95_ms": pct(self.to_sample, 95),
            "to_sample_max_ms": pct(self.to_sample, 100),
        }


@dataclass(frozen=True)
class NotebookOptions:
    """Keyboard and pad mapping.

    Attributes:
        speeds: velocity at full command per axis (x, y, z: m/s; roll, pitch, yaw: rad/s).
        bindings: ``(KeyboardEvent.code, axis, sign)`` triples.
        pad_axes: the generic axes of the pad's x and y.
        slow_keys: keys that multiply the speeds by ``slow_factor`` while held.
        slow_factor: precision mode factor.
        stale_after: s without an event or heartbeat after which the velocity reads zero.
        world_rotations: rotations about world axes (else about the body's).
    """

    speeds: tuple[float, ...] = (0.2, 0.2, 0.2, 1.0, 1.0, 1.0)
    bindings: tuple[tuple[str, str, float], ...] = DEFAULT_BINDINGS
    pad_axes: tuple[str, str] = ("x", "y")
    slow_keys: tuple[str, ...] = ("ShiftLeft", "ShiftRight")
    slow_factor: float = 0.25
    stale_after: float | None = 0.25
    world_rotations: bool = True

    def __post_init__(self) -> None:
        check_speeds(self.speeds)
        for _, axis, _ in self.bindings:
            axis_index(axis)
        if len(self.pad_axes) != 2:
            raise DeviceError(f"pad_axes needs two axes, got {self.pad_axes}")
        for axis in self.pad_axes:
            axis_index(axis)
        if not self.slow_factor >= 0:
            raise DeviceError(f"slow_factor must be >= 0, got {self.slow_factor}")


class NotebookDevice(RateDevice):
    """Keyboard and on-screen joystick in a notebook (see the module docstring).

    Args:
        space: the configuration space.
        q0: initial configuration.
        widget: a :class:`JoystickWidget`, or any object with the attributes ``held``
            (key codes), ``pad`` ([x, y]) and ``beat`` (int); created when ``None``.
        options: the mapping (:class:`NotebookOptions`).

    Display it (``display(device)``, or the last expression of a cell) to show the pad.

    Attributes:
        rejected: widget states refused (malformed pad values).
        latency: the delays of the input events (:class:`InputLatency`).
    """

    name = "keyboard"
    in_process = True
    _NAMES = ("held", "pad", "beat", "stamp")

    def __init__(
        self,
        space: ConfigurationSpace,
        q0: np.ndarray,
        widget: Any = None,
        options: NotebookOptions | None = None,
    ) -> None:
        self.options = options if options is not None else NotebookOptions()
        super().__init__(
            space, q0, self.options.speeds, self.options.stale_after, self.options.world_rotations
        )
        self.widget = widget if widget is not None else _joystick_widget_class()()
        self._bindings: dict[str, list[tuple[int, float]]] = {}
        for code, axis, sign in self.options.bindings:
            self._bindings.setdefault(code, []).append((axis_index(axis), float(sign)))
        self._pad_index = [axis_index(a) for a in self.options.pad_axes]
        self._lock = threading.Lock()
        self._held: frozenset[str] = frozenset()
        self._pad = np.zeros(2)
        self._events = 0
        self._polled: tuple | None = None
        self.rejected = 0
        self.latency = InputLatency()
        self._stamp_seen = self._stamp_of(self.widget)[0]
        self._last_input = 0.0  # browser time of the latest input event logged
        self._unsampled: list[float] = []  # browser times of input events not sampled yet
        self._applying: list[float] = []  # those the current read applies
        self._observing = hasattr(self.widget, "observe")
        if self._observing:
            self.widget.observe(self._on_change, names=list(self._NAMES))
        self._on_change(None)

    # -- widget side (any thread) ----------------------------------------------------------
    def _snapshot(self) -> tuple[frozenset[str], np.ndarray, int, bool]:
        """(held keys, pad, beat, whether the pad value was valid) read from the widget."""
        held = frozenset(str(k) for k in (getattr(self.widget, "held", ()) or ()))
        try:
            values = np.asarray(getattr(self.widget, "pad", (0.0, 0.0)), dtype=float).ravel()
            valid = values.shape == (2,) and bool(np.all(np.isfinite(values)))
        except (TypeError, ValueError):
            values, valid = np.zeros(2), False
        pad = np.clip(values, -1.0, 1.0) if valid else np.zeros(2)
        return held, pad, int(getattr(self.widget, "beat", 0) or 0), valid

    @staticmethod
    def _stamp_of(widget: Any) -> tuple[int, list[float]]:
        """(sequence number, browser times in s of the input events it lists) of a message."""
        try:
            stamp = [float(v) for v in getattr(widget, "stamp", (0, 0))]
        except (TypeError, ValueError):
            return 0, []
        return (int(stamp[0]), [t / 1e3 for t in stamp[2:]]) if len(stamp) >= 2 else (0, [])

    def _store(self, held: frozenset[str], pad: np.ndarray, beat: int, valid: bool) -> None:
        received = time.time()
        seq, times = self._stamp_of(self.widget)
        with self._lock:
            self._held, self._pad = held, pad
            self._events += 1
            self._polled = (held, tuple(pad), beat, valid)
            if not valid:
                self.rejected += 1
            fresh = seq != self._stamp_seen
            self._stamp_seen = seq
            for t_event in times:  # each input event once (a message lists the unacknowledged)
                if t_event > self._last_input:
                    self._last_input = t_event
                    self.latency.to_kernel.append(received - t_event)
                    self._unsampled.append(t_event)
        if fresh and hasattr(self.widget, "ack"):
            self.widget.ack = seq  # tells the browser its input got through

    def _on_change(self, change: Any) -> None:
        self._store(*self._snapshot())

    def input_latency(self) -> dict[str, float | int]:
        """Delays of the input events so far (see :class:`InputLatency`)."""
        with self._lock:
            return self.latency.summary()

    def _poll(self) -> None:
        held, pad, beat, valid = self._snapshot()
        if (held, tuple(pad), beat, valid) != self._polled:
            self._store(held, pad, beat, valid)

    # -- the command -----------------------------------------------------------------------
    def axes_command(self, held: frozenset[str], pad: np.ndarray) -> np.ndarray:
        """The generic axes command ``u`` (6 values in [-1, 1], times ``slow_factor``)."""
        u = np.zeros(len(AXES))
        for code in held:
            for index, sign in self._bindings.get(code, ()):
                u[index] += sign
        for index, value in zip(self._pad_index, pad, strict=True):
            u[index] += value
        u = np.clip(u, -1.0, 1.0)
        if any(k in held for k in self.options.slow_keys):
            u *= self.options.slow_factor
        return u

    def velocity_for(self, held: frozenset[str], pad: np.ndarray) -> np.ndarray:
        """The tangent velocity of a widget state."""
        return self.velocity_of((held, pad))

    # -- RateDevice ------------------------------------------------------------------------
    def _latest(self) -> tuple[int, tuple[frozenset[str], np.ndarray]]:
        if not self._observing:
            self._poll()
        with self._lock:
            self._applying, self._unsampled = self._unsampled, []  # taken with the command
            return self._events, (self._held, self._pad.copy())

    def _axes(self, state: tuple[frozenset[str], np.ndarray]) -> np.ndarray:
        return self.axes_command(*state)

    def read(self, t: float) -> DeviceSample | None:
        """The integrated configuration at ``t``; logs the delay of the input it applies."""
        self._applying = []
        sample = super().read(t)
        if self._applying:  # (a read that returns a sample took the command with them)
            now = time.time()
            with self._lock:
                self.latency.to_sample.extend(now - t_event for t_event in self._applying)
        return sample

    def close(self) -> None:
        if self._observing:
            with contextlib.suppress(ValueError):  # already removed
                self.widget.unobserve(self._on_change, names=list(self._NAMES))
            self._observing = False

    def _repr_mimebundle_(self, **kwargs: Any) -> Any:
        method = getattr(self.widget, "_repr_mimebundle_", None)
        return method(**kwargs) if method is not None else {"text/plain": repr(self)}
