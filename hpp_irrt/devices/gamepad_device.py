"""A gamepad in Jupyter through ``ipywidgets.Controller``, a rate device.

``ipywidgets.Controller`` reads the browser's Gamepad API (a secure context such as
localhost, a button press before the pad shows up, a visible tab). Each configured axis or
analog button adds ``sign · D(value)`` on its generic axis, ``D`` a dead zone; the velocity
follows :mod:`~hpp_irrt.devices.rate_device`. The browser sends values only when they
change, so a stick held perfectly still looks like a stale one: the gamepad's timeout is
longer (1 s) than the keyboard's and can be disabled.

Trait observers (on a subshell thread with JupyterLab ≥ 4.4 and ipykernel ≥ 7) copy the
controller's state under a lock; an object without ``observe`` is polled at each ``read``.
The device lives in the kernel's process (``in_process = True``). ipywidgets is optional
(``pip install "hpp-irrt[notebooks]"``), imported when a controller is created.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..spaces.configuration_space import ConfigurationSpace
from .errors import DeviceDisconnected, DeviceError, import_optional
from .notebook_device import INSTALL_HINT
from .rate_device import RateDevice, axis_index, check_speeds, with_scaled_speeds
from .rate_integrator import AXES, deadzone

#: (axes values, buttons values, connected) of a controller.
GamepadState = tuple[tuple[float, ...], tuple[float, ...], bool]


@dataclass(frozen=True)
class GamepadOptions:
    """Gamepad mapping (W3C "standard" layout by default).

    Attributes:
        index: which gamepad (``navigator.getGamepads()`` index).
        axes: ``(gamepad axis index, generic axis, sign)``: left stick x/y → x/y, right stick
            x → yaw, right stick y → z (browser y axes point down, hence the signs).
        buttons: ``(button index, generic axis, sign)`` of analog buttons: bumpers (4, 5) →
            roll, triggers (6, 7) → pitch.
        speeds: velocity at full command per axis (x, y, z: problem units/s; roll, pitch,
            yaw: rad/s); ``None``: :data:`~hpp_irrt.devices.rate_device.DEFAULT_SPEEDS`, x, y, z
            relative to the problem's scale (``problem_scale`` of the device).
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
    speeds: tuple[float, ...] | None = None
    deadzone: float = 0.1
    stale_after: float | None = 1.0
    world_rotations: bool = True

    def __post_init__(self) -> None:
        check_speeds(self.speeds)
        for _, axis, _ in (*self.axes, *self.buttons):
            axis_index(axis)
        if not 0.0 <= self.deadzone < 1.0:
            raise DeviceError(f"deadzone must be in [0, 1), got {self.deadzone}")


class GamepadDevice(RateDevice):
    """A gamepad through ``ipywidgets.Controller`` (see the module docstring).

    Args:
        space: the configuration space.
        q0: initial configuration.
        controller: an ``ipywidgets.Controller``, or any object with ``axes`` and
            ``buttons`` (sequences of objects with a ``value``) and ``connected``; created
            when ``None``.
        options: the mapping (:class:`GamepadOptions`).
        problem_scale: the problem's interaction scale (default speeds are relative to it).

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
        problem_scale: float = 1.0,
    ) -> None:
        self.options = with_scaled_speeds(options or GamepadOptions(), problem_scale)
        super().__init__(
            space, q0, self.options.speeds, self.options.stale_after, self.options.world_rotations
        )
        if controller is None:
            widgets = import_optional("ipywidgets", "the gamepad", INSTALL_HINT)
            controller = widgets.Controller(index=self.options.index)
        self.controller = controller
        self._lock = threading.Lock()
        self._state: GamepadState = ((), (), False)
        self._events = 0
        self._was_connected = False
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

    def _snapshot(self) -> GamepadState:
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

    # -- RateDevice ------------------------------------------------------------------------
    def _latest(self) -> tuple[int, GamepadState]:
        if not self._observing:
            self._on_change(None)
        with self._lock:
            events, state = self._events, self._state
        if state[2]:
            self._was_connected = True
        elif self._was_connected:
            raise DeviceDisconnected("the gamepad was disconnected")
        return events, state

    def _axes(self, state: GamepadState) -> np.ndarray:
        return self.axes_command(state[0], state[1])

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
