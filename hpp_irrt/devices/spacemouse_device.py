"""A 3Dconnexion SpaceMouse through ``pyspacemouse``: a 6-axis rate controller.

The cap's deflection ``a = (x, y, z, roll, pitch, yaw)`` ∈ [-1, 1]⁶ (``pyspacemouse``'s
non-blocking ``read()``) is turned into a velocity per axis::

    u_k = sign_k · speed_k · D(a_k),      D(a) = sign(a) · max(|a| − δ, 0) / (1 − δ)

``δ`` the dead zone (fraction of full deflection; ``D`` is continuous and reaches 1 at full
deflection), ``speed`` in problem units/s for x, y, z (by default relative to the problem's
interaction scale, :mod:`hpp_irrt.scale`) and rad/s for roll, pitch, yaw. ``u`` is mapped to
the tangent space (:func:`~hpp_irrt.devices.rate_integrator.axis_matrix`) and integrated by
a :class:`~hpp_irrt.devices.rate_integrator.RateIntegrator` (rotations about world axes,
translations clamped to the bounds, zero velocity once no report came for ``stale_after``).

A reader thread, started by ``start()`` in the process that polls the device, reads the HID
device every ``poll_period`` s and publishes the latest deflection under a lock; ``read(t)``
never blocks. If the reader thread dies (unplugged device), ``read`` raises
:class:`~hpp_irrt.devices.errors.DeviceDisconnected`.

``pyspacemouse`` is an optional dependency (``pip install "hpp-irrt[spacemouse]"``), imported
only when a SpaceMouse is used. It needs the hidapi library (Debian: ``libhidapi-dev`` or
``libhidapi-hidraw0``) and read/write access to ``/dev/hidraw*`` (a udev rule).
"""

from __future__ import annotations

import importlib
import logging
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..spaces.configuration_space import ConfigurationSpace
from .base import DeviceSample
from .errors import DeviceDisconnected, DeviceError, DeviceUnavailable
from .rate_device import RateDevice, check_speeds, with_scaled_speeds
from .rate_integrator import AXES, deadzone

log = logging.getLogger(__name__)

INSTALL_HINT = 'pip install "hpp-irrt[spacemouse]"'
HIDAPI_HINT = (
    "the hidapi library is missing: install it (Debian/Ubuntu: apt-get install libhidapi-dev, "
    "or libhidapi-hidraw0; macOS: brew install hidapi)"
)
PERMISSION_HINT = (
    "permission denied on /dev/hidraw*: add a udev rule giving your user access to the "
    'SpaceMouse (e.g. KERNEL=="hidraw*", ATTRS{idVendor}=="256f", MODE="0666" in '
    "/etc/udev/rules.d/99-spacemouse.rules, then replug it)"
)


@dataclass(frozen=True)
class SpaceMouseOptions:
    """Rate mapping of a SpaceMouse.

    Attributes:
        speeds: velocity at full command per axis (x, y, z: problem units/s; roll, pitch,
            yaw: rad/s); ``None``: :data:`~hpp_irrt.devices.rate_device.DEFAULT_SPEEDS`, x, y, z
            relative to the problem's scale (``problem_scale`` of the device).
        signs: ±1 per axis, to flip an axis.
        deadzone: ``δ``, fraction of full deflection read as zero.
        stale_after: s without a HID report after which the velocity reads zero (``None``:
            never).
        device: ``pyspacemouse`` device name (``None``: the first one found).
        device_index: which one of several identical devices.
        axis_convention: ``pyspacemouse`` axis convention (2.x); ``hid_z_up`` is right-handed
            with z up, like the scenes.
        poll_period: s between two reads of the reader thread.
        world_rotations: rotations about world axes (else about the body's).
    """

    speeds: tuple[float, ...] | None = None
    signs: tuple[float, ...] = (1.0, 1.0, 1.0, 1.0, 1.0, 1.0)
    deadzone: float = 0.05
    stale_after: float | None = 0.5
    device: str | None = None
    device_index: int = 0
    axis_convention: str | None = "hid_z_up"
    poll_period: float = 0.001
    world_rotations: bool = True

    def __post_init__(self) -> None:
        check_speeds(self.speeds)
        if len(self.signs) != len(AXES):
            raise DeviceError(f"signs need one value per axis {AXES}, got {self.signs}")
        if not 0.0 <= self.deadzone < 1.0:
            raise DeviceError(f"deadzone must be in [0, 1), got {self.deadzone}")
        if not self.poll_period > 0:
            raise DeviceError(f"poll_period must be > 0 s, got {self.poll_period}")


def _import_pyspacemouse() -> Any:
    try:
        return importlib.import_module("pyspacemouse")
    except ImportError as exc:
        raise DeviceUnavailable(
            f"the SpaceMouse needs pyspacemouse, which is not installed: {INSTALL_HINT}"
        ) from exc
    except OSError as exc:  # older easyhid load hidapi at import
        raise DeviceUnavailable(f"cannot load pyspacemouse: {HIDAPI_HINT} ({exc})") from exc


def _open_error(exc: BaseException) -> DeviceError:
    """The device error explaining why ``pyspacemouse.open`` failed."""
    text = str(exc)
    lowered = text.lower()
    if isinstance(exc, PermissionError) or "permission" in lowered or "failed to open" in lowered:
        return DeviceUnavailable(
            f"SpaceMouse found but cannot be opened: {PERMISSION_HINT} ({text})"
        )
    if isinstance(exc, AttributeError) or "hid api" in lowered or "hidapi" in lowered:
        return DeviceUnavailable(f"cannot talk to HID devices: {HIDAPI_HINT} ({text})")
    if "no connected" in lowered or "not found" in lowered or "no hid device" in lowered:
        return DeviceUnavailable(
            "no SpaceMouse found: plug it in (it should appear in /dev/hidraw*), or name it "
            f"with SpaceMouseOptions(device=...) ({text})"
        )
    if isinstance(exc, ValueError):
        return DeviceError(f"SpaceMouse: {text}")
    return DeviceUnavailable(f"cannot open the SpaceMouse: {type(exc).__name__}: {text}")


def _deflection(state: Any) -> tuple[float | None, np.ndarray]:
    """``(timestamp or None, (x, y, z, roll, pitch, yaw))`` of a pyspacemouse state."""
    if hasattr(state, "x"):
        values = [getattr(state, name) for name in AXES]
        return getattr(state, "t", None), np.asarray(values, dtype=float)
    values = list(state)  # 1.x: (t, x, y, z, roll, pitch, yaw, buttons)
    return values[0], np.asarray(values[1:7], dtype=float)


class SpaceMouseDevice(RateDevice):
    """A SpaceMouse as a rate device (see the module docstring).

    Args:
        space: the configuration space.
        q0: initial configuration.
        options: the rate mapping (:class:`SpaceMouseOptions`).
        opener: a callable returning an opened device with non-blocking ``read()`` and
            ``close()`` (default: ``pyspacemouse.open`` with the options); for tests and
            custom drivers.
        problem_scale: the problem's interaction scale (default speeds are relative to it).

    Raises:
        DeviceUnavailable: pyspacemouse is not installed (at construction); hidapi missing,
            no device, permission denied (at ``start``).
    """

    name = "spacemouse"
    in_process = False

    def __init__(
        self,
        space: ConfigurationSpace,
        q0: np.ndarray,
        options: SpaceMouseOptions | None = None,
        opener: Callable[[], Any] | None = None,
        problem_scale: float = 1.0,
    ) -> None:
        self.options = with_scaled_speeds(options or SpaceMouseOptions(), problem_scale)
        if opener is None:
            _import_pyspacemouse()  # fail early, in the process that builds the device
        gain = np.asarray(self.options.speeds) * np.asarray(self.options.signs)
        super().__init__(space, q0, gain, self.options.stale_after, self.options.world_rotations)
        self._opener = opener
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._device: Any = None
        self._error: BaseException | None = None
        self._deflection = np.zeros(len(AXES))
        self._reports = 0

    # -- pickling (the device is built in the main process, started in the device process) -
    def __getstate__(self) -> dict[str, Any]:
        if self._thread is not None:
            raise DeviceError("a started SpaceMouseDevice cannot be sent to another process")
        state = self.__dict__.copy()
        for key in ("_lock", "_stop"):
            del state[key]
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._lock = threading.Lock()
        self._stop = threading.Event()

    # -- opening and the reader thread -----------------------------------------------------
    def _open(self) -> Any:
        if self._opener is not None:
            try:
                return self._opener()
            except DeviceError:
                raise
            except Exception as exc:
                raise _open_error(exc) from exc
        module = _import_pyspacemouse()
        kwargs: dict[str, Any] = {"device_index": self.options.device_index}
        if self.options.device is not None:
            kwargs["device"] = self.options.device
        if self.options.axis_convention is not None and hasattr(module, "AxisConvention"):
            kwargs["axis_convention"] = self.options.axis_convention
        try:
            return module.open(**kwargs)
        except Exception as exc:
            raise _open_error(exc) from exc

    def start(self) -> None:
        """Open the device, start the reader thread; back at ``q0``, clock restarted."""
        if self._thread is not None:
            return
        super().start()
        self._error = None
        self._device = self._open()
        if self._device is None:  # pyspacemouse 1.x returns None when nothing is found
            raise DeviceUnavailable("no SpaceMouse found: plug it in (see /dev/hidraw*)")
        self._stop.clear()
        self._thread = threading.Thread(target=self._run, name="spacemouse-reader", daemon=True)
        self._thread.start()
        log.info("SpaceMouse opened")

    def _run(self) -> None:
        last_stamp: float | None = None
        last_values: np.ndarray | None = None
        try:
            while not self._stop.is_set():
                state = self._device.read()
                if state is not None:
                    stamp, values = _deflection(state)
                    new = stamp != last_stamp if stamp is not None else True
                    if stamp is None and last_values is not None:
                        new = not np.array_equal(values, last_values)
                    if new and np.all(np.isfinite(values)):
                        with self._lock:
                            self._deflection = values
                            self._reports += 1
                    last_stamp, last_values = stamp, values
                time.sleep(self.options.poll_period)
        except Exception as exc:  # the device went away: read() reports it
            log.warning("SpaceMouse reader stopped: %s", exc)
            self._error = exc

    # -- Device ----------------------------------------------------------------------------
    @property
    def reports(self) -> int:
        """HID reports received so far."""
        with self._lock:
            return self._reports

    def read(self, t: float) -> DeviceSample | None:
        """The integrated configuration at ``t`` (``None`` if ``t`` is not after the last)."""
        if self._thread is None:
            raise DeviceError("SpaceMouseDevice.read before start()")
        if self._error is not None or not self._thread.is_alive():
            raise DeviceDisconnected(
                f"the SpaceMouse stopped answering: {self._error or 'reader thread ended'}"
            ) from self._error
        return super().read(t)

    def _latest(self) -> tuple[int, np.ndarray]:
        with self._lock:
            return self._reports, self._deflection.copy()

    def _axes(self, state: np.ndarray) -> np.ndarray:
        return deadzone(state, self.options.deadzone)

    def close(self) -> None:
        """Stop the reader thread and close the device."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=1.0)
        self._thread = None
        if self._device is not None:
            try:
                self._device.close()
            except Exception as exc:  # closing a vanished device
                log.debug("closing the SpaceMouse: %s", exc)
            self._device = None
