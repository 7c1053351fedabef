"""The interaction-device abstraction: timestamped configurations in, forces out.

A device is polled by the session's device loop (:mod:`hpp_irrt.session`), at up to
1 kHz, in a separate process when it can be (``in_process = False``: simulated users,
SpaceMouse, haptic arms) or in a thread of the main process when it must live there
(notebook widgets, whose events arrive in the kernel).

``read(t)`` is non-blocking: it returns the latest sample the device has (a configuration
of the problem's space, the device's own mapping from its pose applied) or ``None`` when
there is nothing new. ``send_force(f)`` renders the planner's pseudo-force on devices
that can (haptic arms) and does nothing elsewhere. ``history`` keeps every sample
returned, for recording.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from .errors import DeviceError

if TYPE_CHECKING:
    from .simulated_user import Dexterity


def check_scale(problem_scale: float) -> float:
    """The problem's interaction scale a device's default lengths are relative to
    (:mod:`hpp_irrt.scale`), checked: a finite number > 0."""
    try:
        value = float(problem_scale)
    except (TypeError, ValueError):
        value = float("nan")
    if not (np.isfinite(value) and value > 0):
        raise DeviceError(f"problem_scale must be > 0 (problem units), got {problem_scale!r}")
    return value


@dataclass
class DeviceSample:
    """One sample: device time (s since ``start``) and the user's configuration."""

    t: float
    q: np.ndarray


@dataclass
class DeviceHistory:
    """Samples returned by a device, in order (for recording and replay)."""

    t: list[float] = field(default_factory=list)
    q: list[np.ndarray] = field(default_factory=list)

    def append(self, sample: DeviceSample) -> None:
        self.t.append(float(sample.t))
        self.q.append(np.asarray(sample.q, dtype=float).copy())

    def __len__(self) -> int:
        return len(self.t)

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        return np.asarray(self.t), (np.asarray(self.q) if self.q else np.zeros((0, 0)))


class Device(ABC):
    """A source of timestamped configurations, optionally rendering forces.

    Attributes:
        nq: size of the configurations it produces.
        name: a short name for reports.
        in_process: whether the device must be polled in the main process (a thread)
            rather than in the session's device process.
        has_force_output: whether ``send_force`` renders anything.
        precise_timing: whether the loop should busy-wait the last 0.3 ms of each period
            for steady ticks (a haptic arm's force rendering); otherwise it only sleeps,
            which costs about 0.2 of a core less at 1 kHz and keeps the rate, with ticks
            up to ~0.2 ms late.
        dexterity: the user's :class:`~hpp_irrt.devices.simulated_user.Dexterity` when it is
            known (a simulated user, the hand of a virtual haptic arm); a session sets the
            planner's sampling spread σ⊥ from it (``None``: the session's default).
        made_for: the problem the device was made for by
            :func:`~hpp_irrt.devices.make_device` (``{"label": ..., "key": ...}``), so that a
            session on another problem refuses it; ``None`` for a device built directly.
    """

    name: str = "device"
    in_process: bool = False
    has_force_output: bool = False
    precise_timing: bool = False
    dexterity: Dexterity | None = None

    def __init__(self, nq: int) -> None:
        self.nq = int(nq)
        self.history = DeviceHistory()
        self.made_for: dict[str, str] | None = None

    def start(self) -> None:  # noqa: B027 - optional hook
        """Open the device (called in the process that polls it, before the first read)."""

    @abstractmethod
    def read(self, t: float) -> DeviceSample | None:
        """The latest sample at loop time ``t`` (s), or ``None`` if there is nothing new.

        Raises :class:`~hpp_irrt.devices.errors.DeviceDisconnected` when the device is gone.
        """

    def send_force(self, force: np.ndarray) -> None:  # noqa: B027 - optional hook
        """Render the pseudo-force (tangent vector, already scaled and saturated)."""

    def close(self) -> None:  # noqa: B027 - optional hook
        """Release the device."""

    def poll(self, t: float) -> DeviceSample | None:
        """``read`` and keep the sample in ``history``."""
        sample = self.read(t)
        if sample is not None:
            self.history.append(sample)
        return sample
