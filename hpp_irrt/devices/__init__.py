"""Interaction devices: timestamped configurations in, pseudo-forces out (SPEC §3).

================  =========================  ===========================================
kind              class                      what
================  =========================  ===========================================
``simulated``     :class:`SimulatedUser`     guide path, minimum jerk, tremor, straying,
                                             compliance to ``Fa``; seeded
``keyboard``      :class:`NotebookDevice`    keys and on-screen pad in Jupyter (anywidget)
``gamepad``       :class:`GamepadDevice`     ``ipywidgets.Controller``
``spacemouse``    :class:`SpaceMouseDevice`  3Dconnexion SpaceMouse (pyspacemouse)
``replay``        :class:`ReplayDevice`      a recorded log (``.npz``: ``t``, ``q``)
``haptic``        :class:`HapticDevice`      arms with force output; without an SDK,
                                             :class:`VirtualHapticDevice`
================  =========================  ===========================================

Rate devices (keyboard, gamepad, SpaceMouse) derive from :class:`RateDevice`: they
integrate velocities with a :class:`RateIntegrator`. Importing this package needs none of the
optional dependencies (anywidget, ipywidgets, pyspacemouse); they are imported when such a
device is created.
"""

from __future__ import annotations

import hashlib
import json
import logging
from typing import TYPE_CHECKING, Any

import numpy as np

from .base import Device, DeviceHistory, DeviceSample
from .errors import DeviceDisconnected, DeviceError, DeviceUnavailable
from .gamepad_device import GamepadDevice, GamepadOptions
from .haptic_device import HapticDevice, HapticOptions, VirtualHapticDevice
from .notebook_device import NotebookDevice, NotebookOptions
from .rate_device import RateDevice
from .rate_integrator import AXES, RateIntegrator, axis_matrix, deadzone
from .replay_device import ReplayDevice
from .simulated_user import DEXTERITIES, Dexterity, SimulatedUser
from .spacemouse_device import SpaceMouseDevice, SpaceMouseOptions

if TYPE_CHECKING:
    from ..problem import Problem
    from ..spaces.configuration_space import ConfigurationSpace

log = logging.getLogger(__name__)

#: Device kinds accepted by :func:`make_device`.
DEVICE_KINDS = ("simulated", "keyboard", "gamepad", "spacemouse", "replay", "haptic")


def __getattr__(name: str) -> Any:
    if name == "JoystickWidget":  # needs anywidget: built on first use
        from . import notebook_device

        return notebook_device.JoystickWidget
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def check_device(device: Device, space: ConfigurationSpace) -> None:
    """Raise :class:`DeviceError` if ``device`` produces configurations of another size."""
    if device.nq != space.nq:
        raise DeviceError(
            f"device {device.name!r} produces configurations of {device.nq} values, but the "
            f"configuration space has nq = {space.nq}"
        )


def problem_label(problem: Problem) -> str:
    """A problem as people name it: ``'hole' (hole_size=0.3)``."""
    items = sorted((getattr(problem, "parameters", None) or {}).items())
    parameters = ", ".join(f"{k}={v!r}" for k, v in items)
    return repr(problem.name) + (f" ({parameters})" if parameters else "")


def problem_key(problem: Problem) -> str:
    """What a device made for a problem depends on: its space (bounds, metric weights), query
    and guide (a digest; works on any object with a problem's attributes)."""
    space = problem.space

    def rounded(a: Any) -> Any:
        return None if a is None else np.round(np.asarray(a, dtype=float), 9).tolist()

    parameters = getattr(problem, "parameters", None) or {}
    data = {
        "name": problem.name,
        "nq": space.nq,
        "parameters": {k: repr(v) for k, v in sorted(parameters.items())},
        "bounds": [rounded(space.lower), rounded(space.upper)],
        "weights": rounded(space.tangent_weights),
        "query": [rounded(problem.q_start), rounded(problem.q_goal)],
        "guide": rounded(problem.guide),
    }
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()


def check_device_for(device: Device, problem: Problem) -> None:
    """Raise :class:`DeviceError` if ``device`` does not fit ``problem``: another size, or
    made by :func:`make_device` for another problem (naming both)."""
    check_device(device, problem.space)
    made_for = getattr(device, "made_for", None)
    if made_for is None or made_for["key"] == problem_key(problem):
        return
    here = problem_label(problem)
    detail = (
        " (same name, but its parameters, bounds, query or guide differ)"
        if made_for["label"] == here
        else ""
    )
    raise DeviceError(
        f"device {device.name!r} was made for problem {made_for['label']}, but this session "
        f"is on problem {here}{detail}: make the device for this problem "
        "(make_device(kind, problem))"
    )


def _guide(problem: Problem) -> np.ndarray:
    if problem.guide is not None:
        return problem.guide
    if problem.q_goal is None:
        raise DeviceError(
            f"{problem.name}: a simulated user needs a guide path ([guide] in the problem file, "
            "or guide=...) or a goal"
        )
    log.info("%s has no guide path: the simulated user goes straight to the goal", problem.name)
    return np.array([problem.q_start, problem.q_goal])


def make_device(
    kind: str,
    problem: Problem,
    dexterity: str | Dexterity = "medium",
    seed: int = 0,
    **options: Any,
) -> Device:
    """A device of ``kind`` for ``problem``.

    Args:
        kind: one of :data:`DEVICE_KINDS`.
        problem: gives the configuration space, the start (initial pose of rate devices) and
            the guide path (of simulated users; start → goal if it has none).
        dexterity, seed: of the simulated user (``simulated``, and the hand holding the
            virtual arm of ``haptic``).
        options: passed to the device's constructor. Besides those: ``guide=`` (simulated,
            haptic), ``q0=`` (rate devices, default the start), ``file=`` or ``t=``/``q=``
            (replay, required), ``trajectory=`` (haptic: the hand, ``t ↦ q``; default a
            simulated user on the guide).

    The device remembers the problem it was made for (:attr:`Device.made_for`): a session on
    another problem refuses it.

    Raises:
        DeviceError: unknown kind (listing the known ones) or bad options;
            DeviceUnavailable: a library or the hardware is missing.
    """
    device = _make_device(kind, problem, dexterity, seed, options)
    device.made_for = {"label": problem_label(problem), "key": problem_key(problem)}
    return device


def _make_device(
    kind: str, problem: Problem, dexterity: str | Dexterity, seed: int, options: dict[str, Any]
) -> Device:
    space = problem.space
    try:
        if kind == "simulated":
            guide = options.pop("guide", None)
            guide = _guide(problem) if guide is None else guide
            return SimulatedUser(space, guide, dexterity, seed, **options)
        if kind in ("keyboard", "gamepad", "spacemouse"):
            q0 = options.pop("q0", problem.q_start)
            cls = {"keyboard": NotebookDevice, "gamepad": GamepadDevice}.get(kind, SpaceMouseDevice)
            return cls(space, q0, **options)
        if kind == "replay":
            file = options.pop("file", None)
            if file is not None:
                device = ReplayDevice.from_npz(file, space)
            elif "t" in options and "q" in options:
                device = ReplayDevice.from_arrays(options.pop("t"), options.pop("q"), space)
            else:
                raise DeviceError("a replay device needs file=... (an .npz log) or t=... and q=...")
            if options:
                raise TypeError(f"unexpected options {sorted(options)}")
            return device
        if kind == "haptic":
            trajectory = options.pop("trajectory", None)
            if trajectory is None:
                guide = options.pop("guide", None)
                guide = _guide(problem) if guide is None else guide
                hand = SimulatedUser(space, guide, dexterity, seed, compliance=0.0)
                trajectory = hand.configuration_at
            return VirtualHapticDevice(space, trajectory, **options)
    except TypeError as exc:  # an option the device does not take
        raise DeviceError(f"{kind} device: {exc}") from exc
    raise DeviceError(f"unknown device kind {kind!r}; known kinds: {', '.join(DEVICE_KINDS)}")


__all__ = [
    "AXES",
    "DEVICE_KINDS",
    "DEXTERITIES",
    "Device",
    "DeviceDisconnected",
    "DeviceError",
    "DeviceHistory",
    "DeviceSample",
    "DeviceUnavailable",
    "Dexterity",
    "GamepadDevice",
    "GamepadOptions",
    "HapticDevice",
    "HapticOptions",
    "NotebookDevice",
    "NotebookOptions",
    "RateDevice",
    "RateIntegrator",
    "ReplayDevice",
    "SimulatedUser",
    "SpaceMouseDevice",
    "SpaceMouseOptions",
    "VirtualHapticDevice",
    "axis_matrix",
    "check_device",
    "check_device_for",
    "deadzone",
    "make_device",
    "problem_key",
    "problem_label",
]
