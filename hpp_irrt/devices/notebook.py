"""Notebook controls: keyboard and on-screen joystick (anywidget), gamepads (ipywidgets).

Both are rate devices. A command is a vector of generic axes ``u ∈ [-1, 1]⁶`` over
``(x, y, z, roll, pitch, yaw)``; the velocity is ``v = A · diag(speed) · u`` with ``A`` the
axis matrix of the space (:func:`~hpp_irrt.devices.rate_integrator.axis_matrix`) and
``speed`` in m/s (x, y, z) and rad/s (roll, pitch, yaw), integrated on the Lie group by a
:class:`~hpp_irrt.devices.rate_integrator.RateIntegrator`.

Keyboard and joystick (:class:`JoystickWidget`, :class:`NotebookDevice`)
    Each held key adds ±1 on its axis (:data:`DEFAULT_BINDINGS`: D/A or →/← for x, W/S or
    ↑/↓ for y, R/F or PageUp/PageDown for z, J/L roll, I/K pitch, Q/E yaw), the pad adds its
    deflection on x and y; each axis is clipped to [-1, 1]; Shift multiplies the speeds by
    ``slow_factor``. Keys are identified by ``KeyboardEvent.code`` (a physical position:
    WASD is where it is on a QWERTY keyboard whatever the layout). The widget sends the held
    keys as a set, its pad deflection, and a heartbeat every 100 ms while anything is held:
    a command not renewed for ``stale_after`` (0.25 s) reads as zero velocity, which stops
    the robot when the tab is closed or hidden or a key-up is lost.

Gamepad (:class:`GamepadDevice`)
    ``ipywidgets.Controller`` (the browser's Gamepad API: a secure context such as
    localhost, a button press before the pad shows up, a visible tab). Each configured axis
    or analog button adds ``sign · D(value)`` on its generic axis, ``D`` a dead zone. The
    browser sends values only when they change, so a stick held perfectly still looks like
    a stale one: the gamepad's timeout is longer (1 s) and can be disabled.

Threads
    With JupyterLab ≥ 4.4 and ipykernel ≥ 7, widget messages are handled on a subshell
    thread while a cell runs; trait observers copy the widget's state into the device under a
    lock, and ``read`` (the device loop's thread) takes a consistent snapshot. An object
    without ``observe`` (a plain object with the same attributes, in tests) is polled at each
    ``read`` instead. Both devices live in the kernel's process (``in_process = True``).

anywidget and ipywidgets are optional (``pip install "hpp-irrt[notebooks]"``): they are
imported when a widget is created, never when this module is.
"""

from __future__ import annotations

import contextlib
import functools
import importlib
import logging
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..configuration_space import ConfigurationSpace
from .base import Device, DeviceSample
from .errors import DeviceDisconnected, DeviceError, DeviceUnavailable
from .rate_integrator import AXES, RateIntegrator, axis_matrix, deadzone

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
.hpp-irrt-pad { position: relative; width: 160px; height: 160px; flex: none;
  border-radius: 50%; background: #eef2f7; border: 1px solid #99a; touch-action: none;
  cursor: grab; }
.hpp-irrt-knob { position: absolute; left: 60px; top: 60px; width: 40px; height: 40px;
  border-radius: 50%; background: #2a7ae2; pointer-events: none; }
.hpp-irrt-status { margin-top: 6px; color: #555; font-family: monospace; }
"""


def _import(name: str, what: str) -> Any:
    try:
        return importlib.import_module(name)
    except ImportError as exc:
        raise DeviceUnavailable(
            f"{what} needs {name}, which is not installed: {INSTALL_HINT}"
        ) from exc


@functools.cache
def _joystick_widget_class() -> type:
    anywidget = _import("anywidget", "the notebook joystick")
    traitlets = _import("traitlets", "the notebook joystick")

    class JoystickWidget(anywidget.AnyWidget):
        """On-screen pad and keyboard capture (JavaScript in ``joystick.js``).

        Traits (synchronised with the browser):
            held: codes of the keys held (a set, sent sorted).
            pad: ``[x, y]`` deflection of the pad, unit disc, y up.
            beat: heartbeat counter, incremented every ``beat_ms`` while anything is held.
            beat_ms: heartbeat period, ms.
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
        instructions = traitlets.Unicode(INSTRUCTIONS).tag(sync=True)

    JoystickWidget.__module__ = __name__
    return JoystickWidget


def __getattr__(name: str) -> Any:
    if name == "JoystickWidget":  # built on first use: importing this module needs no anywidget
        return _joystick_widget_class()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _axis_index(axis: str) -> int:
    try:
        return AXES.index(axis)
    except ValueError:
        raise DeviceError(f"unknown axis {axis!r}; axes are {', '.join(AXES)}") from None


def _check_speeds(speeds: tuple[float, ...]) -> None:
    if len(speeds) != len(AXES) or not all(np.isfinite(s) and s >= 0 for s in speeds):
        raise DeviceError(f"speeds need one value >= 0 per axis {AXES}, got {speeds}")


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
        _check_speeds(self.speeds)
        for _, axis, _ in self.bindings:
            _axis_index(axis)
        if len(self.pad_axes) != 2:
            raise DeviceError(f"pad_axes needs two axes, got {self.pad_axes}")
        for axis in self.pad_axes:
            _axis_index(axis)
        if not self.slow_factor >= 0:
            raise DeviceError(f"slow_factor must be >= 0, got {self.slow_factor}")


class NotebookDevice(Device):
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
    """

    name = "keyboard"
    in_process = True

    def __init__(
        self,
        space: ConfigurationSpace,
        q0: np.ndarray,
        widget: Any = None,
        options: NotebookOptions | None = None,
    ) -> None:
        super().__init__(space.nq)
        self.space = space
        self.options = options if options is not None else NotebookOptions()
        self.widget = widget if widget is not None else _joystick_widget_class()()
        self._integrator = RateIntegrator(
            space, q0, self.options.stale_after, self.options.world_rotations
        )
        self.q0 = self._integrator.q
        self._gain = axis_matrix(space) * np.asarray(self.options.speeds)
        self._bindings: dict[str, list[tuple[int, float]]] = {}
        for code, axis, sign in self.options.bindings:
            self._bindings.setdefault(code, []).append((_axis_index(axis), float(sign)))
        self._pad_index = [_axis_index(a) for a in self.options.pad_axes]
        self._lock = threading.Lock()
        self._held: frozenset[str] = frozenset()
        self._pad = np.zeros(2)
        self._events = 0
        self._seen = 0
        self._polled: tuple | None = None
        self._last_t: float | None = None
        self.rejected = 0
        self._observing = hasattr(self.widget, "observe")
        if self._observing:
            self.widget.observe(self._on_change, names=["held", "pad", "beat"])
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

    def _store(self, held: frozenset[str], pad: np.ndarray, beat: int, valid: bool) -> None:
        with self._lock:
            self._held, self._pad = held, pad
            self._events += 1
            self._polled = (held, tuple(pad), beat, valid)
            if not valid:
                self.rejected += 1

    def _on_change(self, change: Any) -> None:
        self._store(*self._snapshot())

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
        return self._gain @ self.axes_command(held, pad)

    # -- Device ----------------------------------------------------------------------------
    def start(self) -> None:
        """Start a run: back at ``q0``, clock restarted (loop times begin again at 0)."""
        self._integrator.reset(self.q0)
        self._last_t = None
        self._seen = -1  # command the widget's current state at the first read

    def read(self, t: float) -> DeviceSample | None:
        """The integrated configuration at ``t`` (``None`` if ``t`` is not after the last)."""
        t = float(t)
        if self._last_t is not None and t <= self._last_t:
            return None
        self._last_t = t
        if not self._observing:
            self._poll()
        with self._lock:
            events, held, pad = self._events, self._held, self._pad.copy()
        if events != self._seen:
            self._seen = events
            self._integrator.command(self.velocity_for(held, pad), t)
        return DeviceSample(t, self._integrator.update(t))

    def close(self) -> None:
        if self._observing:
            with contextlib.suppress(ValueError):  # already removed
                self.widget.unobserve(self._on_change, names=["held", "pad", "beat"])
            self._observing = False

    def _repr_mimebundle_(self, **kwargs: Any) -> Any:
        method = getattr(self.widget, "_repr_mimebundle_", None)
        return method(**kwargs) if method is not None else {"text/plain": repr(self)}


@dataclass(frozen=True)
class GamepadOptions:
    """Gamepad mapping (W3C "standard" layout by default).

    Attributes:
        index: which gamepad (``navigator.getGamepads()`` index).
        axes: ``(gamepad axis index, generic axis, sign)``: left stick x/y → x/y, right stick
            x → yaw, right stick y → z (browser y axes point down, hence the signs).
        buttons: ``(button index, generic axis, sign)`` of analog buttons: bumpers (4, 5) →
            roll, triggers (6, 7) → pitch.
        speeds: velocity at full deflection (x, y, z: m/s; roll, pitch, yaw: rad/s).
        deadzone: fraction of full deflection read as zero.
        stale_after: s without any change after which the velocity reads zero (``None``:
            never; 1 s by default because a stick held still sends nothing).
        world_rotations: rotations about world axes (else about the body's).
    """

    index: int = 0
    axes: tuple[tuple[int, str, float], ...] = (
        (0, "x", 1.0),
        (1, "y", -1.0),
        (2, "yaw", -1.0),
        (3, "z", -1.0),
    )
    buttons: tuple[tuple[int, str, float], ...] = (
        (4, "roll", -1.0),
        (5, "roll", 1.0),
        (6, "pitch", -1.0),
        (7, "pitch", 1.0),
    )
    speeds: tuple[float, ...] = (0.2, 0.2, 0.2, 1.0, 1.0, 1.0)
    deadzone: float = 0.1
    stale_after: float | None = 1.0
    world_rotations: bool = True

    def __post_init__(self) -> None:
        _check_speeds(self.speeds)
        for _, axis, _ in (*self.axes, *self.buttons):
            _axis_index(axis)
        if not 0.0 <= self.deadzone < 1.0:
            raise DeviceError(f"deadzone must be in [0, 1), got {self.deadzone}")


class GamepadDevice(Device):
    """A gamepad through ``ipywidgets.Controller`` (see the module docstring).

    Args:
        space: the configuration space.
        q0: initial configuration.
        controller: an ``ipywidgets.Controller``, or any object with ``axes`` and
            ``buttons`` (sequences of objects with a ``value``) and ``connected``; created
            when ``None``.
        options: the mapping (:class:`GamepadOptions`).

    ``read`` raises :class:`DeviceDisconnected` once a gamepad that was connected is gone.
    """

    name = "gamepad"
    in_process = True

    def __init__(
        self,
        space: ConfigurationSpace,
        q0: np.ndarray,
        controller: Any = None,
        options: GamepadOptions | None = None,
    ) -> None:
        super().__init__(space.nq)
        self.space = space
        self.options = options if options is not None else GamepadOptions()
        if controller is None:
            widgets = _import("ipywidgets", "the gamepad")
            controller = widgets.Controller(index=self.options.index)
        self.controller = controller
        self._integrator = RateIntegrator(
            space, q0, self.options.stale_after, self.options.world_rotations
        )
        self.q0 = self._integrator.q
        self._gain = axis_matrix(space) * np.asarray(self.options.speeds)
        self._lock = threading.Lock()
        self._state: tuple[tuple[float, ...], tuple[float, ...], bool] = ((), (), False)
        self._events = 0
        self._seen = 0
        self._was_connected = False
        self._last_t: float | None = None
        self._watched: list[Any] = []
        self._observing = hasattr(controller, "observe")
        if self._observing:
            controller.observe(self._on_controller, names=["axes", "buttons", "connected"])
            self._watch_inputs()
        self._on_change(None)

    # -- controller side (any thread) ------------------------------------------------------
    def _watch_inputs(self) -> None:
        for widget in self._watched:
            widget.unobserve(self._on_change, names=["value"])
        self._watched = [
            w for w in (*self.controller.axes, *self.controller.buttons) if hasattr(w, "observe")
        ]
        for widget in self._watched:
            widget.observe(self._on_change, names=["value"])

    def _on_controller(self, change: Any) -> None:
        if change is not None and change.get("name") in ("axes", "buttons"):
            self._watch_inputs()
        self._on_change(change)

    def _snapshot(self) -> tuple[tuple[float, ...], tuple[float, ...], bool]:
        def values(items: Any) -> tuple[float, ...]:
            out = []
            for item in items or ():
                v = float(getattr(item, "value", 0.0) or 0.0)
                out.append(v if np.isfinite(v) else 0.0)
            return tuple(out)

        c = self.controller
        return (
            values(getattr(c, "axes", ())),
            values(getattr(c, "buttons", ())),
            bool(getattr(c, "connected", False)),
        )

    def _on_change(self, change: Any) -> None:
        state = self._snapshot()
        with self._lock:
            if state != self._state:
                self._state = state
                self._events += 1

    # -- the command -----------------------------------------------------------------------
    def axes_command(self, axes: tuple[float, ...], buttons: tuple[float, ...]) -> np.ndarray:
        """The generic axes command ``u`` (6 values in [-1, 1]) of a gamepad state."""
        u = np.zeros(len(AXES))
        for source, mapping in ((axes, self.options.axes), (buttons, self.options.buttons)):
            for index, axis, sign in mapping:
                if index < len(source):
                    u[AXES.index(axis)] += sign * float(
                        deadzone(source[index], self.options.deadzone)
                    )
        return np.clip(u, -1.0, 1.0)

    # -- Device ----------------------------------------------------------------------------
    def start(self) -> None:
        """Start a run: back at ``q0``, clock restarted (loop times begin again at 0)."""
        self._integrator.reset(self.q0)
        self._last_t = None
        self._seen = -1  # command the gamepad's current state at the first read

    def read(self, t: float) -> DeviceSample | None:
        """The integrated configuration at ``t`` (``None`` if ``t`` is not after the last)."""
        t = float(t)
        if self._last_t is not None and t <= self._last_t:
            return None
        self._last_t = t
        if not self._observing:
            self._on_change(None)
        with self._lock:
            events, (axes, buttons, connected) = self._events, self._state
        if connected:
            self._was_connected = True
        elif self._was_connected:
            raise DeviceDisconnected("the gamepad was disconnected")
        if events != self._seen:
            self._seen = events
            self._integrator.command(self._gain @ self.axes_command(axes, buttons), t)
        return DeviceSample(t, self._integrator.update(t))

    def close(self) -> None:
        if self._observing:
            for widget in self._watched:
                widget.unobserve(self._on_change, names=["value"])
            self._watched = []
            self.controller.unobserve(self._on_controller, names=["axes", "buttons", "connected"])
            self._observing = False

    def _repr_mimebundle_(self, **kwargs: Any) -> Any:
        method = getattr(self.controller, "_repr_mimebundle_", None)
        return method(**kwargs) if method is not None else {"text/plain": repr(self)}
