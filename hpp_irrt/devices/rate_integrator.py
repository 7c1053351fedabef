"""Rate control: velocity commands (joystick, keyboard, SpaceMouse) integrated into a pose.

A rate device does not give a pose but a velocity ``v`` (a tangent vector per second:
m/s for translations, rad/s for rotations). The configuration follows it on the Lie group::

    q(t + dt) = clamp(q(t) ⊕ v·dt)

with ``⊕`` the configuration space's ``integrate`` (Pinocchio) and ``clamp`` bringing the
vector coordinates (the root translation) back inside the bounds, so that a user who keeps
pushing slides along the boundary instead of leaving the workspace.

Rotations
    Tangent vectors hold the angular velocity in the *body* frame. Users think of rotations
    about the axes of the scene, so by default (``world_rotations=True``) the angular part of
    each SO(3) block of a command is a world-frame ``ω_w`` and is rotated into the body frame
    at each step, ``ω_b = Rᵀ ω_w`` (R the block's current rotation). Over one step this is
    exact: ``exp(ω_w dt)·R = R·exp(Rᵀ ω_w dt)``. SO(2) and translations need no change
    (translations are already world-frame in the steering model).

Stale commands
    A command is valid for ``stale_after`` seconds after it arrived (default 0.25 s). Past
    that, the velocity reads zero: a closed browser tab, a lost key-up or a frozen driver
    must not leave the robot drifting. Devices whose hardware repeats its state while held
    (heartbeats of the notebook widget, HID reports of a SpaceMouse) refresh the command
    well within that time. Integration stops exactly at ``t_command + stale_after``.

Generic axes
    Devices speak of six generic axes ``(x, y, z, roll, pitch, yaw)``; :func:`axis_matrix`
    maps them to the tangent space of a configuration space: the leading translation
    coordinates (the root's) take ``x, y[, z]``, the root's SO(3) block ``roll, pitch, yaw``
    (ωx, ωy, ωz), or its SO(2) block ``yaw``. Axes the space lacks are dropped (a planar
    robot ignores z, roll, pitch).
"""

from __future__ import annotations

import logging

import numpy as np
import pinocchio as pin

from ..errors import ConfigurationError
from ..spaces.configuration_space import ConfigurationSpace
from .errors import DeviceError

log = logging.getLogger(__name__)

#: Names of the generic device axes, in order.
AXES = ("x", "y", "z", "roll", "pitch", "yaw")


def axis_matrix(space: ConfigurationSpace) -> np.ndarray:
    """The (nv, 6) matrix taking generic axes ``(x, y, z, roll, pitch, yaw)`` to tangents.

    Raises :class:`DeviceError` when the space has neither a translation nor a rotation
    block a device can drive.
    """
    M = np.zeros((space.nv, len(AXES)))
    translation = 0  # generic translation axes used so far
    rotation = False
    for b in space.blocks:
        if b.kind == "vector" and not b.rotational:
            if rotation:  # translations of the root come first; later ones are not driven
                break
            for k in range(min(b.nv, 3 - translation)):
                M[b.iv + k, translation + k] = 1.0
            translation += min(b.nv, 3 - translation)
        elif b.kind == "so3" and not rotation:
            for k in range(3):
                M[b.iv + k, 3 + k] = 1.0
            rotation = True
        elif b.kind == "so2" and not rotation:
            M[b.iv, 5] = 1.0
            rotation = True
        elif rotation or translation:
            break
    if not (translation or rotation):
        raise DeviceError("the configuration space has no translation or rotation to drive")
    return M


def deadzone(a: np.ndarray | float, delta: float) -> np.ndarray:
    """``D(a) = sign(a)·max(|a| − δ, 0)/(1 − δ)`` for deflections ``a`` clipped to [-1, 1].

    Continuous, zero for ``|a| ≤ δ``, ±1 at full deflection.
    """
    a = np.clip(np.asarray(a, dtype=float), -1.0, 1.0)
    return np.sign(a) * np.maximum(np.abs(a) - delta, 0.0) / (1.0 - delta)


class RateIntegrator:
    """Integrates velocity commands into a configuration on the space's Lie group.

    Args:
        space: the configuration space.
        q0: initial configuration (checked: size, unit rotations, bounds).
        stale_after: seconds after which a command that was not renewed reads as zero
            velocity (default 0.25 s). ``None`` disables the timeout.
        world_rotations: whether the angular parts of SO(3) blocks of commands are given in
            the world frame (default) rather than the body frame of the tangent space.

    Times are those of the caller's clock (s), the same for :meth:`command` and
    :meth:`update`. Not thread safe: devices whose commands come from another thread hold
    a lock around it.
    """

    def __init__(
        self,
        space: ConfigurationSpace,
        q0: np.ndarray,
        stale_after: float | None = 0.25,
        world_rotations: bool = True,
    ) -> None:
        if stale_after is not None and not stale_after > 0:
            raise DeviceError(f"stale_after must be > 0 seconds or None, got {stale_after}")
        self.space = space
        self.stale_after = None if stale_after is None else float(stale_after)
        self.world_rotations = bool(world_rotations)
        self._so3 = [b for b in space.blocks if b.kind == "so3"]
        self._q = self._checked(q0)
        self._v = np.zeros(space.nv)
        self._t_command = -np.inf
        self._t: float | None = None
        self.commands = 0

    def _checked(self, q: np.ndarray) -> np.ndarray:
        try:
            return self.space.check(q, "rate device initial configuration")
        except ConfigurationError as exc:
            raise DeviceError(str(exc)) from exc

    @property
    def q(self) -> np.ndarray:
        """The current configuration (a copy)."""
        return self._q.copy()

    def reset(self, q: np.ndarray, t: float | None = None) -> None:
        """Jump to configuration ``q`` (checked) and drop the current command."""
        self._q = self._checked(q)
        self._v = np.zeros(self.space.nv)
        self._t_command = -np.inf
        self._t = None if t is None else float(t)

    def command(self, v: np.ndarray, t: float) -> None:
        """Set the velocity (tangent vector per second) from time ``t`` on.

        Raises :class:`DeviceError` for a wrong size or a NaN/inf value.
        """
        v = np.asarray(v, dtype=float).ravel()
        if v.shape != (self.space.nv,):
            raise DeviceError(f"velocity command must have {self.space.nv} values, got {v.size}")
        if not np.all(np.isfinite(v)):
            raise DeviceError(f"velocity command contains NaN or inf: {v.tolist()}")
        if self._t is not None and t > self._t:
            self.update(t)  # the previous command holds until now
        self._v = v.copy()
        self._t_command = float(t)
        self.commands += 1

    def is_stale(self, t: float) -> bool:
        """Whether the last command is older than ``stale_after`` at time ``t``."""
        return self.stale_after is not None and t - self._t_command > self.stale_after

    def velocity(self, t: float) -> np.ndarray:
        """The velocity in effect at time ``t`` (zero once stale)."""
        return np.zeros(self.space.nv) if self.is_stale(t) else self._v.copy()

    def update(self, t: float) -> np.ndarray:
        """Integrate up to time ``t`` and return the configuration (a copy).

        The first call only sets the clock. A time earlier than the previous one changes
        nothing.
        """
        t = float(t)
        if self._t is None or t <= self._t:
            if self._t is None:
                self._t = t
            return self._q.copy()
        end = t
        if self.stale_after is not None:
            end = min(t, self._t_command + self.stale_after)
        dt = end - self._t
        self._t = t
        if dt > 0.0 and np.any(self._v):
            self._q = self._step(self._v * dt)
        return self._q.copy()

    def _step(self, dq: np.ndarray) -> np.ndarray:
        if self.world_rotations:
            dq = dq.copy()
            for b in self._so3:
                rotation = pin.Quaternion(self._q[b.iq : b.iq + 4]).toRotationMatrix()
                dq[b.iv : b.iv + 3] = rotation.T @ dq[b.iv : b.iv + 3]
        q = self.space.integrate(self._q, dq)
        m = self.space.vector_mask
        q[m] = np.clip(q[m], self.space.lower[m], self.space.upper[m])
        return q
