"""Leg inverse kinematics on the Pinocchio model of the character.

Each leg of ``human.urdf`` has six revolute joints (hip Z, X, Y, knee Z, ankle Z, X), so a
6-D foot pose determines it. We solve ``log6(M_f(q)⁻¹·M_f*) = 0`` for both feet with a
damped Newton step on the six joints of each leg:

``e = log6(M⁻¹M*)``, ``J_e = −Jlog6(M*⁻¹M)·J_f`` (``J_f`` the foot frame Jacobian in the
local frame), ``Δq = −J_eᵀ (J_e J_eᵀ + λ I)⁻¹ e`` with ``λ`` growing with ``‖e‖²`` and the
step length capped, then clip to the URDF joint limits. Frames are solved in sequence,
each warm-started from the previous one, so two or three iterations suffice; the residual
``‖e‖`` (m and rad mixed) is returned per foot so callers can check that the feet reached
their targets.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .human import HumanModel


@dataclass(frozen=True)
class LegIKOptions:
    """Newton iterations per solve, stopping tolerance on ``‖e‖`` (m/rad), damping
    ``λ = damping + adaptive_damping·‖e‖²`` (Levenberg-Marquardt style: large steps far from
    the solution are damped, the final convergence is quadratic) and the largest joint step
    per iteration (rad)."""

    max_iterations: int = 30
    tolerance: float = 1e-6
    damping: float = 1e-8
    adaptive_damping: float = 1e-2
    max_step: float = 0.3


#: Bent-knee leg used as the first guess when a leg starts straight (singular).
_BENT_LEG = np.array([0.2, 0.0, 0.0, 0.4, -0.2, 0.0])


class LegIK:
    """Solve both legs of :class:`HumanModel` for two foot poses."""

    def __init__(self, human: HumanModel, options: LegIKOptions | None = None) -> None:
        self.human = human
        self.options = options if options is not None else LegIKOptions()
        self.model = human.model
        self.data = human.model.createData()
        self._lower = human.lower[human.leg_q]
        self._upper = human.upper[human.leg_q]

    def solve(self, q: np.ndarray, targets: list[pin.SE3]) -> tuple[np.ndarray, np.ndarray]:
        """Configuration ``q`` with both legs moved to reach ``targets`` (left, right foot
        frame poses in the world); returns ``(q, residual (2,))``."""
        model, data, human, opt = self.model, self.data, self.human, self.options
        q = np.array(q, dtype=float)
        for f in range(2):
            if q[human.leg_q[f, 3]] < 0.05:
                q[human.leg_q[f]] = _BENT_LEG
        residual = np.zeros(2)
        done = [False, False]
        eye = np.eye(6)
        for _ in range(opt.max_iterations):
            pin.forwardKinematics(model, data, q)
            pin.computeJointJacobians(model, data, q)
            for f in range(2):
                fid = int(human.foot_frames[f])
                m = pin.updateFramePlacement(model, data, fid)
                err_m = m.actInv(targets[f])
                e = pin.log6(err_m).vector
                residual[f] = float(np.linalg.norm(e))
                if residual[f] < opt.tolerance:
                    done[f] = True
                    continue
                done[f] = False
                j = pin.getFrameJacobian(model, data, fid, pin.LOCAL)[:, human.leg_v[f]]
                j = -pin.Jlog6(err_m.inverse()) @ j
                lam = opt.damping + opt.adaptive_damping * residual[f] ** 2
                dq = -j.T @ np.linalg.solve(j @ j.T + lam * eye, e)
                big = np.max(np.abs(dq))
                if big > opt.max_step:
                    dq *= opt.max_step / big
                idx = human.leg_q[f]
                q[idx] = np.clip(q[idx] + dq, self._lower[f], self._upper[f])
            if done[0] and done[1]:
                break
        else:
            pin.forwardKinematics(model, data, q)
            for f in range(2):
                fid = int(human.foot_frames[f])
                m = pin.updateFramePlacement(model, data, fid)
                residual[f] = float(np.linalg.norm(pin.log6(m.actInv(targets[f])).vector))
        return q, residual
