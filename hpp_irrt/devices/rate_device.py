"""Rate devices: the user commands a velocity, the device integrates it into a pose.

A command is a vector of generic axes ``u ∈ [-1, 1]⁶`` over ``(x, y, z, roll, pitch, yaw)``
(:data:`~hpp_irrt.devices.rate_integrator.AXES`); the velocity is
``v = A · diag(gain) · u`` with ``A`` the axis matrix of the space
(:func:`~hpp_irrt.devices.rate_integrator.axis_matrix`) and ``gain`` the speed at full
command, problem units/s (x, y, z) and rad/s (roll, pitch, yaw). By default the translation
speeds are relative to the problem's interaction scale (:data:`DEFAULT_SPEEDS`,
:mod:`hpp_irrt.scale`: the same share of the scene per second whatever its units); speeds
given in a device's options are absolute. A
:class:`~hpp_irrt.devices.rate_integrator.RateIntegrator` integrates it on the Lie group,
and a command not renewed for ``stale_after`` reads as zero velocity (a closed tab, a lost
key-up, a reader that died).

Subclasses (keyboard and pad, gamepad, SpaceMouse) only say where the command comes from:
:meth:`RateDevice._latest` returns an event counter and the raw input state, and
:meth:`RateDevice._axes` turns a state into ``u``; the integrator is commanded again only
when the counter moved.
"""

from __future__ import annotations

from abc import abstractmethod
from dataclasses import replace
from typing import Any, TypeVar

import numpy as np

from ..spaces.configuration_space import ConfigurationSpace
from .base import Device, DeviceSample, check_scale
from .errors import DeviceError
from .rate_integrator import AXES, RateIntegrator, axis_matrix

#: Default speeds at full command per generic axis: x, y, z in problem scales per second
#: (multiplied by the problem's interaction scale), roll, pitch, yaw in rad/s.
DEFAULT_SPEEDS = (0.2, 0.2, 0.2, 1.0, 1.0, 1.0)

Options = TypeVar("Options")


def axis_index(axis: str) -> int:
    """Index of a generic axis in :data:`AXES` (a :class:`DeviceError` naming it if unknown)."""
    try:
        return AXES.index(axis)
    except ValueError:
        raise DeviceError(f"unknown axis {axis!r}; axes are {', '.join(AXES)}") from None


def check_speeds(speeds: tuple[float, ...] | None) -> None:
    """Refuse speeds that are not one finite value ≥ 0 per generic axis (``None``: the
    defaults)."""
    if speeds is None:
        return
    try:
        valid = len(speeds) == len(AXES) and all(np.isfinite(s) and s >= 0 for s in speeds)
    except TypeError:
        valid = False
    if not valid:
        raise DeviceError(f"speeds need one value >= 0 per axis {AXES}, got {speeds!r}")


def with_scaled_speeds(options: Options, problem_scale: float) -> Options:
    """``options`` with absolute ``speeds``: the ones given, or :data:`DEFAULT_SPEEDS` with
    the translations multiplied by ``problem_scale``."""
    if options.speeds is not None:
        return options
    scale = check_scale(problem_scale)
    speeds = tuple(v * scale if i < 3 else v for i, v in enumerate(DEFAULT_SPEEDS))
    return replace(options, speeds=speeds)


class RateDevice(Device):
    """A device commanded in velocity (see the module docstring).

    Args:
        space: the configuration space.
        q0: initial configuration (normalised by the integrator).
        gain: velocity at full command per generic axis (m/s, rad/s; signs allowed).
        stale_after: s without a new command after which the velocity reads zero
            (``None``: never).
        world_rotations: rotations about world axes (else about the body's).
    """

    def __init__(
        self,
        space: ConfigurationSpace,
        q0: np.ndarray,
        gain: np.ndarray,
        stale_after: float | None,
        world_rotations: bool,
    ) -> None:
        super().__init__(space.nq)
        self.space = space
        self._integrator = RateIntegrator(space, q0, stale_after, world_rotations)
        self.q0 = self._integrator.q
        self._gain = axis_matrix(space) * np.asarray(gain, dtype=float)
        self._seen = -1
        self._last_t: float | None = None

    @abstractmethod
    def _latest(self) -> tuple[int, Any]:
        """(event counter, input state) now; the counter moves whenever the input changes."""

    @abstractmethod
    def _axes(self, state: Any) -> np.ndarray:
        """The generic axes command ``u`` of an input state."""

    def velocity_of(self, state: Any) -> np.ndarray:
        """The tangent velocity an input state commands."""
        return self._gain @ self._axes(state)

    def start(self) -> None:
        """Start a run: back at ``q0``, clock restarted (loop times begin again at 0)."""
        self._integrator.reset(self.q0)
        self._last_t = None
        self._seen = -1  # command the current input state at the first read

    def read(self, t: float) -> DeviceSample | None:
        """The integrated configuration at ``t`` (``None`` if ``t`` is not after the last)."""
        t = float(t)
        if self._last_t is not None and t <= self._last_t:
            return None
        self._last_t = t
        events, state = self._latest()
        if events != self._seen:
            self._seen = events
            self._integrator.command(self.velocity_of(state), t)
        return DeviceSample(t, self._integrator.update(t))
