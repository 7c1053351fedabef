"""Haptic arms: a handle pose in, a force out (Haption Virtuose, Force Dimension, …).

A real SDK implements two methods of :class:`HapticDevice`: ``read_pose()`` — the latest
handle pose in the device's workspace frame (a ``pin.SE3`` or a position, metres) and its
timestamp — and ``apply_force(f)`` — render a workspace force ``f`` (3 values, newtons,
already saturated to ``max_force``). The base class does the rest.

Pose → configuration
    The handle's placement in the world is ``M = offset · (R_dev, scale·p_dev)``: the device
    workspace is placed by ``offset`` (a ``pin.SE3``) and its translations are multiplied by
    ``scale`` (problem units of the scene per metre of the handle; by default the problem's
    interaction scale per metre, :mod:`hpp_irrt.scale`, so that the arm's workspace covers the
    same share of any scene whatever its units). The robot's root takes ``M``:
    ``q = q_base ⊕ (p, φ)`` on the configuration space (``integrate``), ``q_base`` the rest
    configuration with an identity root, ``p`` the translation and ``φ = log₃(R)`` (free
    flyer) or the yaw ``atan2(R₁₀, R₀₀)`` (planar; translation-only roots keep ``p`` only,
    dropping z). A position-only device keeps the rotation of ``offset``. Coordinates that
    the root does not own come from ``q_rest``. Translations are clamped to the bounds.

Pseudo-force → workspace force (SPEC §3)
    With ``a`` the translation part of the planner's pseudo-force ``Fa`` (world frame, problem
    units)::

        f_world = F · a / max(‖a‖, ε),      f = clip(R_offsetᵀ f_world, ‖f‖ ≤ max_force)

    ``F`` the amplitude (N), ``ε`` the saturation distance (problem units; by default 0.05
    scale): farther than ε the user feels a constant ``F`` towards where the planner points,
    closer a spring of stiffness ``F/ε`` that vanishes with ``Fa`` instead of chattering. The
    rotational part of ``Fa`` is not rendered (most arms have no torque output; a 6-DOF SDK
    can override :meth:`HapticDevice.send_force`).

:class:`VirtualHapticDevice` simulates an arm whose handle is held by a scripted hand
(``t ↦ configuration``), records the forces it is asked to render and, with a finite
``hand_stiffness`` (N/m), lets the handle yield along them by ``f / k``.
"""

from __future__ import annotations

import logging
from abc import abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np
import pinocchio as pin

from ..errors import ConfigurationError
from ..spaces.configuration_space import ConfigurationSpace
from .base import Device, DeviceSample, check_scale
from .errors import DeviceError
from .rate_integrator import axis_matrix

log = logging.getLogger(__name__)

#: Defaults relative to the problem's interaction scale ``s``: scene per handle metre (s/m),
#: saturation distance (s).
DEFAULT_SCALE = 1.0
DEFAULT_SATURATION = 0.05


@dataclass(frozen=True)
class HapticOptions:
    """Mapping between a haptic arm's workspace and the configuration space.

    Attributes:
        scale: scene units (problem units) per metre of handle motion (> 0); ``None``:
            :data:`DEFAULT_SCALE` × the problem's interaction scale.
        offset: placement of the device's workspace frame in the world.
        force_amplitude: ``F``, force rendered when ``Fa`` is farther than
            ``saturation_distance``, N.
        saturation_distance: ``ε``, problem units; below it the force decreases linearly to
            zero. ``None``: :data:`DEFAULT_SATURATION` × the problem's interaction scale.
        max_force: the arm's limit, N; every force sent is clipped to it.
        clamp_to_bounds: bring the root translation back inside the bounds.
    """

    scale: float | None = None
    offset: pin.SE3 = field(default_factory=pin.SE3.Identity)
    force_amplitude: float = 1.0
    saturation_distance: float | None = None
    max_force: float = 3.0
    clamp_to_bounds: bool = True

    def __post_init__(self) -> None:
        for key in ("scale", "saturation_distance", "max_force"):
            value = getattr(self, key)
            if value is None and key != "max_force":
                continue
            if not (isinstance(value, int | float) and np.isfinite(value) and value > 0):
                raise DeviceError(f"haptic option {key} must be > 0, got {value!r}")
        if not (np.isfinite(self.force_amplitude) and self.force_amplitude >= 0):
            raise DeviceError(
                f"haptic option force_amplitude must be >= 0 N, got {self.force_amplitude}"
            )

    def at_scale(self, problem_scale: float) -> HapticOptions:
        """A copy with absolute values: the defaults (``None``) × ``problem_scale``."""
        s = check_scale(problem_scale)
        return replace(
            self,
            scale=DEFAULT_SCALE * s if self.scale is None else self.scale,
            saturation_distance=(
                DEFAULT_SATURATION * s
                if self.saturation_distance is None
                else self.saturation_distance
            ),
        )


class HapticDevice(Device):
    """Base of haptic arms: implement :meth:`read_pose` and :meth:`apply_force`.

    Args:
        space: the configuration space.
        options: the workspace mapping and force rendering (:class:`HapticOptions`).
        q_rest: configuration giving the coordinates the root does not own (default: the
            neutral configuration).
        problem_scale: the problem's interaction scale (the defaults of ``options`` are
            relative to it).

    Attributes:
        options: the options in effect (absolute values).
        now: loop time (s) of the current :meth:`read`; a simulated arm uses it as its clock.
        last_force: the last workspace force rendered (N).
    """

    name = "haptic"
    in_process = False
    has_force_output = True
    precise_timing = True

    def __init__(
        self,
        space: ConfigurationSpace,
        options: HapticOptions | None = None,
        q_rest: np.ndarray | None = None,
        problem_scale: float = 1.0,
    ) -> None:
        super().__init__(space.nq)
        self.space = space
        self.options = (options or HapticOptions()).at_scale(problem_scale)
        self.now = 0.0
        self.last_force = np.zeros(3)
        self._axes = axis_matrix(space)  # (nv, 6): generic axes → tangent
        self._rotation = "none"
        for b in space.blocks:
            if self._axes[b.iv : b.iv + b.nv, 3:].any():
                self._rotation = b.kind
        try:
            rest = space.neutral() if q_rest is None else space.check(q_rest, "haptic q_rest")
        except ConfigurationError as exc:
            raise DeviceError(str(exc)) from exc
        self._base = rest.copy()
        for b in space.blocks:  # the root at the identity placement
            if self._axes[b.iv : b.iv + b.nv].any():
                self._base[b.iq : b.iq + b.nq] = space.neutral()[b.iq : b.iq + b.nq]
        self._last_stamp: float | None = None

    # -- to implement ----------------------------------------------------------------------
    @abstractmethod
    def read_pose(self) -> tuple[float, pin.SE3 | np.ndarray] | None:
        """Latest handle pose in the workspace frame and its device timestamp (s), or None."""

    @abstractmethod
    def apply_force(self, force: np.ndarray) -> None:
        """Render the workspace force (3 values, N, already clipped to ``max_force``)."""

    # -- mappings --------------------------------------------------------------------------
    def pose_to_configuration(self, pose: pin.SE3 | np.ndarray) -> np.ndarray:
        """The configuration whose root is at the handle's (scaled, offset) placement."""
        if isinstance(pose, pin.SE3):
            local = pin.SE3(pose.rotation, self.options.scale * pose.translation)
        else:
            p = np.asarray(pose, dtype=float).ravel()
            if p.shape != (3,):
                raise DeviceError(f"haptic pose must be a pin.SE3 or 3 values, got {p.size}")
            local = pin.SE3(np.eye(3), self.options.scale * p)
        world = self.options.offset * local
        rotation = np.zeros(3)
        if self._rotation == "so3":
            rotation = pin.log3(world.rotation)
        elif self._rotation == "so2":
            R = world.rotation
            rotation[2] = np.arctan2(R[1, 0], R[0, 0])
        v = self._axes @ np.concatenate([world.translation, rotation])
        q = self.space.integrate(self._base, v)
        if self.options.clamp_to_bounds:
            m = self.space.vector_mask
            q[m] = np.clip(q[m], self.space.lower[m], self.space.upper[m])
        return q

    def configuration_to_pose(self, q: np.ndarray) -> pin.SE3:
        """The handle pose (workspace frame) that maps to configuration ``q``'s root."""
        generic = self._axes.T @ self.space.difference(self._base, q)
        if self._rotation == "so3":
            R = pin.exp3(generic[3:])
        else:
            R = pin.rpy.rpyToMatrix(0.0, 0.0, float(generic[5]))
        local = self.options.offset.inverse() * pin.SE3(R, generic[:3])
        return pin.SE3(local.rotation, local.translation / self.options.scale)

    def workspace_force(self, fa: np.ndarray) -> np.ndarray:
        """``F·a/max(‖a‖, ε)`` in the workspace frame, clipped to ``max_force`` (N)."""
        fa = np.asarray(fa, dtype=float).ravel()
        if fa.shape != (self.space.nv,):
            raise DeviceError(f"force must have {self.space.nv} values, got {fa.size}")
        a = (self._axes.T @ fa)[:3]
        o = self.options
        f_world = o.force_amplitude * a / max(float(np.linalg.norm(a)), o.saturation_distance)
        f = o.offset.rotation.T @ f_world
        norm = float(np.linalg.norm(f))
        if norm > o.max_force:
            f *= o.max_force / norm
        return f

    # -- Device ----------------------------------------------------------------------------
    def start(self) -> None:
        """Start a run (subclasses open the arm, then call ``super().start()``)."""
        self._last_stamp = None

    def read(self, t: float) -> DeviceSample | None:
        """The configuration of the latest handle pose; ``None`` if its timestamp is old."""
        self.now = float(t)
        reading = self.read_pose()
        if reading is None:
            return None
        stamp, pose = reading
        if self._last_stamp is not None and stamp <= self._last_stamp:
            return None
        self._last_stamp = float(stamp)
        return DeviceSample(self.now, self.pose_to_configuration(pose))

    def send_force(self, force: np.ndarray) -> None:
        """Render the planner's pseudo-force ``Fa`` (tangent at the user, m) on the arm."""
        fa = np.asarray(force, dtype=float).ravel()
        if not np.all(np.isfinite(fa)):
            log.warning("%s: not rendering a non-finite force %s", self.name, fa.tolist())
            return
        self.last_force = self.workspace_force(fa)
        self.apply_force(self.last_force.copy())

    def close(self) -> None:
        """Release the arm; renders a zero force first (subclasses call ``super().close()``)."""
        self.last_force = np.zeros(3)
        self.apply_force(np.zeros(3))


class VirtualHapticDevice(HapticDevice):
    """A simulated arm whose handle follows a scripted hand, recording the forces rendered.

    Args:
        space: the configuration space.
        trajectory: the hand, ``t (s) ↦ configuration`` (e.g. a
            :meth:`SimulatedUser.configuration_at <hpp_irrt.devices.simulated_user.
            SimulatedUser.configuration_at>`, or a constant for an idle user).
        options: the workspace mapping (:class:`HapticOptions`).
        hand_stiffness: stiffness of the grip, N/m; the handle yields by ``f / k`` along the
            rendered force (``None``: a rigid grip).
        q_rest: coordinates the root does not own.
        problem_scale: the problem's interaction scale (see :class:`HapticDevice`).

    Attributes:
        forces: ``(loop time, workspace force)`` for every force rendered.
    """

    name = "virtual haptic"

    def __init__(
        self,
        space: ConfigurationSpace,
        trajectory: Callable[[float], np.ndarray],
        options: HapticOptions | None = None,
        hand_stiffness: float | None = None,
        q_rest: np.ndarray | None = None,
        problem_scale: float = 1.0,
    ) -> None:
        super().__init__(space, options, q_rest, problem_scale)
        if hand_stiffness is not None and not (np.isfinite(hand_stiffness) and hand_stiffness > 0):
            raise DeviceError(f"hand_stiffness must be > 0 N/m or None, got {hand_stiffness}")
        self.trajectory = trajectory
        self.hand_stiffness = hand_stiffness
        self.forces: list[tuple[float, np.ndarray]] = []

    def read_pose(self) -> tuple[float, pin.SE3]:
        pose = self.configuration_to_pose(np.asarray(self.trajectory(self.now), dtype=float))
        if self.hand_stiffness is not None:
            pose = pin.SE3(pose.rotation, pose.translation + self.last_force / self.hand_stiffness)
        return self.now, pose

    def apply_force(self, force: np.ndarray) -> None:
        self.forces.append((self.now, np.asarray(force, dtype=float).copy()))

    def force_array(self) -> tuple[np.ndarray, np.ndarray]:
        """Times (M,) and workspace forces (M, 3) rendered so far."""
        if not self.forces:
            return np.zeros(0), np.zeros((0, 3))
        return np.array([t for t, _ in self.forces]), np.array([f for _, f in self.forces])
