"""ANIMATE: the locomotion controller, from a root trajectory to whole-body frames.

At each frame (``dt = 1/fps``) the controller

1. reads the root pose ``(x, y, θ)`` and the body-frame control
   ``c = (v, ω, v_l) = (Rᵀ·ṗ, θ̇)`` of the trajectory;
2. weights the gait samples in the control space (trilinear on the sample grid or
   barycentric on a triangulation, :mod:`hpp_irrt.locomotion.control_space`); controls
   outside the library's range are clamped to it, with a warning;
3. advances the gait phase with the interpolated period, ``φ_{k+1} = φ_k + dt/T̄``
   (trapezoidal), so the cycle stays continuous when the speeds change;
4. blends every sample quantity with the same weights — period, duty factor, foot offsets,
   rocker pitches, swing lift, and the pelvis offset and joint angles read at phase ``φ``
   on each sample's cycle (linear between its ``K`` phase points);
5. places the footsteps on the actual trajectory, raises the pelvis no higher than the
   stance legs reach, and solves the legs by inverse kinematics
   (:mod:`hpp_irrt.locomotion.synthesis`) so the stance feet stay fixed on the floor.

The character starts standing (the trajectory starts at rest, its first stances are
anchored at the start pose) and stops standing: after the motion, the body stays at its
final pose while the gait runs on at the standing sample until both feet have stepped to
their standing place next to it, then holds that pose ``settle_hold`` seconds.

At a control equal to a sample's and held constant, the frames reproduce that sample
(same footstep rule, same foot profiles, same pelvis curve, same IK).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

import numpy as np

from .animation import Animation, Footstep
from .gait_library import GaitLibrary
from .human import HumanModel
from .ik import LegIK, LegIKOptions
from .synthesis import FOOT_PHASE_OFFSET, GaitFrames, plan_footsteps, synthesize
from .trajectory import RootTrajectory

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class ControllerOptions:
    """``fps`` frames per second; ``settle_hold`` seconds of standing kept at the end;
    ``reach_margin`` fraction of the leg length a stance leg may stretch to (as in the gait
    model); ``ik`` the leg IK settings."""

    fps: float = 30.0
    settle_hold: float = 0.5
    reach_margin: float = 0.995
    ik: LegIKOptions = field(default_factory=LegIKOptions)


class LocomotionController:
    """Whole-body animation of :class:`HumanModel` along root trajectories."""

    def __init__(
        self,
        library: GaitLibrary,
        human: HumanModel | None = None,
        options: ControllerOptions | None = None,
    ) -> None:
        self.library = library
        self.human = human if human is not None else HumanModel()
        self.options = options if options is not None else ControllerOptions()
        self.ik = LegIK(self.human, self.options.ik)
        if library.joints.shape[2] != len(self.human.actuated_names):
            raise ValueError(
                f"gait library has {library.joints.shape[2]} joints, the human model "
                f"{len(self.human.actuated_names)}"
            )

    # ------------------------------------------------------------------ blending
    def weights(self, controls: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Sample indices and convex weights for controls ``(F, 3)``; clamps and warns."""
        idx, w, clamped = self.library.interpolator.weights(controls)
        if clamped.any():
            lo, hi = self.library.controls.min(axis=0), self.library.controls.max(axis=0)
            excess = np.max(np.maximum(controls - hi, lo - controls), axis=0)
            log.warning(
                "%d of %d frames have controls (v, ω, v_l) beyond the gait library's range "
                "[%s, %s] (by up to %s): clamped to the nearest samples",
                int(clamped.sum()),
                controls.shape[0],
                np.round(lo, 3).tolist(),
                np.round(hi, 3).tolist(),
                np.round(np.maximum(excess, 0.0), 3).tolist(),
            )
        return idx, w

    def _blend(self, name: str, idx: np.ndarray, w: np.ndarray) -> np.ndarray:
        values = getattr(self.library, name)[idx]  # (F, k, ...)
        return np.einsum("fk,fk...->f...", w, values)

    def _blend_curve(
        self, name: str, idx: np.ndarray, w: np.ndarray, phase: np.ndarray
    ) -> np.ndarray:
        curves = getattr(self.library, name)  # (S, K, D)
        k = curves.shape[1]
        x = (phase - np.floor(phase)) * k
        k0 = np.floor(x).astype(int) % k
        k1 = (k0 + 1) % k
        a = (x - np.floor(x))[:, None, None]
        v = (1.0 - a) * curves[idx, k0[:, None]] + a * curves[idx, k1[:, None]]
        return np.einsum("fk,fkd->fd", w, v)

    def gait_frames(self, phase: np.ndarray, idx: np.ndarray, w: np.ndarray) -> GaitFrames:
        """Blended gait quantities at every frame."""
        return GaitFrames(
            phase=phase,
            duty=self._blend("duty", idx, w),
            pelvis=self._blend_curve("pelvis", idx, w, phase),
            joints=self._blend_curve("joints", idx, w, phase),
            foot_offset=self._blend("foot_offset", idx, w),
            heel_strike_pitch=self._blend("heel_strike_pitch", idx, w),
            toe_off_pitch=self._blend("toe_off_pitch", idx, w),
            swing_lift=self._blend("swing_lift", idx, w),
        )

    def periods(self, idx: np.ndarray, w: np.ndarray) -> np.ndarray:
        """The blended gait period (s) of each frame."""
        return self._blend("period", idx, w)

    def standing(self) -> tuple[np.ndarray, np.ndarray, float, float]:
        """Sample indices ``(1, k)`` and weights of the standing control ``(0, 0, 0)``, and
        its gait period (s) and duty factor."""
        idx0, w0 = self.library.interpolator.weights(np.zeros((1, 3)))[:2]
        return (
            idx0,
            w0,
            float(self._blend("period", idx0, w0)[0]),
            float(self._blend("duty", idx0, w0)[0]),
        )

    def stop_phase(self, phase: float) -> float:
        """The phase at which a gait run on at the standing sample from ``phase`` has both
        feet stepped next to the body, in double support (where the settling stops)."""
        duty = self.standing()[3]
        need = [
            np.ceil(phase - FOOT_PHASE_OFFSET[f] - 0.5 * duty) + FOOT_PHASE_OFFSET[f]
            for f in range(2)
        ]
        return float(max(phase, *need))

    # ------------------------------------------------------------------ animation
    def animate(self, trajectory: RootTrajectory, phase0: float = 0.0) -> Animation:
        """Whole-body frames along ``trajectory`` (see the module docstring)."""
        start = time.perf_counter()
        opt = self.options
        dt = 1.0 / opt.fps
        n = max(1, int(np.ceil(trajectory.duration / dt - 1e-9)))
        times = np.arange(n + 1) * dt
        body = trajectory(times)
        controls = trajectory.controls(times)
        controls[-1] = 0.0  # at rest at the end
        idx, w = self.weights(controls)
        period = self.periods(idx, w)
        phase = phase0 + np.concatenate(
            [[0.0], np.cumsum(0.5 * dt * (1 / period[1:] + 1 / period[:-1]))]
        )

        # Final settling: the gait runs at the standing sample until both feet have stepped
        # next to the final pose, then the phase stops (double support) for settle_hold s.
        idx0, w0, t_stand, _ = self.standing()
        phi_end = float(phase[-1])
        phi_stop = self.stop_phase(phi_end)
        n_ext = int(np.ceil((phi_stop - phi_end) * t_stand / dt - 1e-9))
        n_hold = int(np.ceil(opt.settle_hold / dt))
        ext_phase = np.minimum(phi_end + np.arange(1, n_ext + n_hold + 1) * dt / t_stand, phi_stop)
        n_all = times.size + ext_phase.size
        times_all = np.arange(n_all) * dt
        body_all = np.vstack([body, np.repeat(body[-1:], ext_phase.size, axis=0)])
        controls_all = np.vstack([controls, np.zeros((ext_phase.size, 3))])
        idx_all = np.vstack([idx, np.repeat(idx0, ext_phase.size, axis=0)])
        w_all = np.vstack([w, np.repeat(w0, ext_phase.size, axis=0)])
        phase_all = np.concatenate([phase, ext_phase])

        frames = self.gait_frames(phase_all, idx_all, w_all)
        plan = plan_footsteps(
            times_all, body_all, frames, rest_start=0.0, rest_end=float(times[-1])
        )
        res = synthesize(self.human, self.ik, times_all, body_all, frames, plan, opt.reach_margin)
        bad = res.ik_residual.max(axis=1) > 1e-3
        if bad.any():
            log.warning(
                "leg IK missed its foot targets at %d of %d frames (largest error %.3g)",
                int(bad.sum()),
                n_all,
                float(res.ik_residual.max()),
            )
        footsteps = _footsteps(plan, times_all)
        anim = Animation(
            times=times_all,
            configurations=res.q,
            root=body_all,
            controls=controls_all,
            phase=phase_all,
            contacts=plan.stance.copy(),
            footsteps=footsteps,
            fps=opt.fps,
            motion_duration=float(trajectory.duration),
            root_path=trajectory.waypoints,
            compute_time=time.perf_counter() - start,
            human=self.human,
        )
        log.info(
            "ANIMATE: %d frames (%.1f s of animation) in %.2f s (%.0fx real time)",
            n_all,
            anim.duration,
            anim.compute_time,
            anim.duration / max(anim.compute_time, 1e-9),
        )
        return anim


def _footsteps(plan, times: np.ndarray) -> list[Footstep]:
    steps = []
    for f in range(2):
        used = np.unique(plan.index[plan.stance[:, f], f])
        for n in used:
            a = plan.anchor(f, n)
            i = n - plan.first[f]
            start = float(max(plan.touchdown[f][i], times[0]))
            end = float(min(plan.liftoff[f][i], times[-1]))
            steps.append(Footstep(f, float(a[0]), float(a[1]), float(a[2]), start, end))
    steps.sort(key=lambda s: (s.start, s.foot))
    return steps
