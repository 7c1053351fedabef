"""ANIMATE, continued: the whole-body frames of a root motion that grows while it is played.

The interactive planner (Algorithm 3) adds a root trajectory at every iteration
(:mod:`.timeline`). Regenerating the animation of the whole walk each time — the paper's
stated weakness — costs more and more as the walk gets longer; :class:`IncrementalAnimator`
makes only the next frames, from what the frames already made leave behind
(:class:`GaitState`):

- **gait phase** — continued from the last frame: ``φ_{k+1} = φ_k + dt·(1/T̄_k + 1/T̄_{k+1})/2``
  while the root moves; at rest the gait runs on at the standing sample until both feet
  have stepped next to the body (:meth:`LocomotionController.stop_phase`), then stops —
  the character stands, in double support, until the root moves again;
- **stance feet** — the anchor of every stance that has begun is frozen: later frames use
  it whatever new trajectory comes, so a stance foot never slides; the anchors of later
  stances come from the root motion at their mid-stance time, looked up ``lookahead``
  seconds ahead, and stay provisional until the foot lands: a swing in progress whose
  landing spot a new trajectory moved bends toward the new spot from where the foot is
  (:meth:`IncrementalAnimator._continue_swing`), without a jump;
- **pelvis height** — the stance legs' reach limit is smoothed over ``context`` seconds of
  frames already made plus the new and look-ahead frames, so the smoothing has no seam;
- **legs** — the inverse kinematics starts from the last frame's configuration, and the
  root quaternion keeps its sign.

Each call to :meth:`IncrementalAnimator.advance` costs the same whatever the length of
the walk: ``n`` frames of IK, and the vectorised gait bookkeeping of ``context + n +
lookahead`` frames.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field, replace
from typing import Protocol

import numpy as np

from .controller import LocomotionController
from .synthesis import (
    FootPlan,
    GaitFrames,
    foot_targets,
    limit_pelvis_height,
    pelvis_height_bound,
    pelvis_poses,
    plan_footsteps,
    smoothstep,
    synthesize,
)

log = logging.getLogger(__name__)


class RootMotion(Protocol):
    """A root motion in session time (:class:`~.timeline.RootTimeline`)."""

    def sample(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Poses ``(n, 3)``, controls ``(n, 3)`` and a moving flag ``(n,)`` at ``times``."""


@dataclass
class GaitState:
    """What the frames made so far leave to the next ones (see the module docstring).

    ``frame`` is the index of the next frame (at time ``frame / fps``); ``anchors[f]`` maps
    stance numbers of foot ``f`` to frozen anchors ``(x, y, ψ)``; ``context`` holds the last
    frames' times, poses, controls and phases."""

    frame: int = 0
    phase: float = 0.0
    moving: bool = False
    phi_stop: float | None = None
    q: np.ndarray | None = None
    anchors: list[dict[int, np.ndarray]] = field(default_factory=lambda: [{}, {}])
    context: dict[str, np.ndarray] = field(default_factory=dict)
    #: per foot in swing at the last frame: (stance it left, its anchor-space position
    #: there, the swing profile m(τ) there, the landing anchor it was heading for)
    swings: list[tuple | None] = field(default_factory=lambda: [None, None])


@dataclass
class FrameBlock:
    """Frames made by one :meth:`IncrementalAnimator.advance`: times (s), whole-body
    configurations, root poses and controls, gait phase, stance flags and stance numbers of
    each foot, leg IK residuals."""

    times: np.ndarray
    configurations: np.ndarray
    root: np.ndarray
    controls: np.ndarray
    phase: np.ndarray
    contacts: np.ndarray
    stance_index: np.ndarray
    anchors: np.ndarray  # (n, 2, 3) the anchor of each foot's current stance (x, y, ψ)
    ik_residual: np.ndarray


def _slice_frames(frames: GaitFrames, sel: slice) -> GaitFrames:
    return GaitFrames(**{k: getattr(frames, k)[sel] for k in frames.__dataclass_fields__})


def _slice_plan(plan: FootPlan, sel: slice) -> FootPlan:
    return replace(
        plan, stance=plan.stance[sel], index=plan.index[sel], progress=plan.progress[sel]
    )


class IncrementalAnimator:
    """Whole-body frames of a growing root motion, a block at a time (module docstring).

    Args:
        controller: the locomotion controller (gait library, human model, IK, fps).
        lookahead: seconds of root motion read ahead for the anchors of coming stances.
        context: seconds of frames already made kept for the pelvis-height smoothing.
    """

    def __init__(
        self, controller: LocomotionController, lookahead: float = 1.2, context: float = 0.4
    ) -> None:
        self.controller = controller
        self.fps = float(controller.options.fps)
        self.dt = 1.0 / self.fps
        self.lookahead = int(np.ceil(lookahead * self.fps))
        self.context_frames = int(np.ceil(context * self.fps))
        self.smoothing_frames = int(np.ceil(0.4 * self.fps))
        _, _, self.stand_period, _ = controller.standing()
        self.state = GaitState()

    def _phases(self, moving: np.ndarray, period: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Phases of the frames following the state's last one, and after each frame the
        phase where the settling at rest stops (NaN while moving): see the module
        docstring."""
        state, dt = self.state, self.dt
        phase, stop = np.empty(moving.size), np.full(moving.size, np.nan)
        phi, phi_stop = state.phase, state.phi_stop
        last = state.context["period"][-1] if state.context else period[0]
        for k in range(moving.size):
            if state.frame == 0 and k == 0:
                pass
            elif moving[k]:
                phi_stop = None
                phi += 0.5 * dt * (1.0 / last + 1.0 / period[k])
            else:
                if phi_stop is None:
                    phi_stop = self.controller.stop_phase(phi)
                phi = min(phi + dt / self.stand_period, phi_stop)
            phase[k] = phi
            stop[k] = np.nan if phi_stop is None else phi_stop
            last = period[k]
        return phase, stop

    def _continue_swing(self, plan: FootPlan, f: int, first: int) -> None:
        """A swing in progress when the last block ended goes on from where the foot is.

        Its landing anchor is provisional (it follows the root motion, which a new
        trajectory may change); where it moved, the anchor of the stance the foot left is
        replaced (for this swing only: that stance is over) by the one that puts the foot,
        on the new landing anchor's profile, where it was at the last frame — the swing
        then bends toward the new landing spot without a jump. Late in the swing
        (``m(τ) > 0.8``) the landing spot is kept instead."""
        swing = self.state.swings[f]
        if swing is None or plan.stance[first, f] or int(plan.index[first, f]) != swing[0]:
            return
        left, where, shape, target = swing
        i = left + 1 - int(plan.first[f])
        if not 0 <= i < len(plan.anchors[f]):
            return
        landing = plan.anchors[f][i]
        if np.allclose(landing, target, atol=1e-6):
            return
        if shape > 0.8:
            plan.anchors[f][i] = target
            return
        start = (where - landing * shape) / (1.0 - shape)
        plan.anchors[f][left - int(plan.first[f])] = start
        self.state.anchors[f][left] = start

    def advance(self, motion: RootMotion, n: int) -> FrameBlock:
        """The next ``n`` frames of ``motion`` (and the state moved past them)."""
        ctrl, state, dt = self.controller, self.state, self.dt
        k0 = state.frame
        times = (k0 + np.arange(n + self.lookahead)) * dt
        body, controls, moving = motion.sample(times)
        idx, w = ctrl.library.interpolator.weights(controls)[:2]
        period = ctrl.periods(idx, w)
        phase, stops = self._phases(moving, period)
        ctx = state.context
        m = len(ctx["times"]) if ctx else 0
        if m:
            c_idx, c_w = ctrl.library.interpolator.weights(ctx["controls"])[:2]
            times_w = np.concatenate([ctx["times"], times])
            body_w = np.vstack([ctx["body"], body])
            phase_w = np.concatenate([ctx["phase"], phase])
            idx_w, w_w = np.vstack([c_idx, idx]), np.vstack([c_w, w])
            controls_w = np.vstack([ctx["controls"], controls])
        else:
            times_w, body_w, phase_w, idx_w, w_w = times, body, phase, idx, w
            controls_w = controls
        frames = ctrl.gait_frames(phase_w, idx_w, w_w)
        plan = plan_footsteps(times_w, body_w, frames, rest_start=0.0 if k0 == 0 else None)
        for f in range(2):
            for number, anchor in state.anchors[f].items():
                i = number - plan.first[f]
                if 0 <= i < len(plan.anchors[f]):
                    plan.anchors[f][i] = anchor
            self._continue_swing(plan, f, m)
        human = ctrl.human
        # the pelvis-height limit is smoothed over a quarter of a second: frames farther
        # ahead than the smoothing reaches do not change it
        near = slice(0, min(len(times_w), m + n + self.smoothing_frames))
        near_frames, near_plan = _slice_frames(frames, near), _slice_plan(plan, near)
        _, foot_pos = foot_targets(near_plan, near_frames, human.foot)
        r_pel, t_pel = pelvis_poses(body_w[near], near_frames.pelvis)
        bound = pelvis_height_bound(
            human, r_pel, t_pel, foot_pos, ctrl.options.reach_margin, near_plan.stance
        )
        z = limit_pelvis_height(t_pel[:, 2], bound, dt)
        frames.pelvis[near, 2] += z - t_pel[:, 2]
        new = slice(m, m + n)
        result = synthesize(
            human,
            ctrl.ik,
            times_w[new],
            body_w[new],
            _slice_frames(frames, new),
            _slice_plan(plan, new),
            ctrl.options.reach_margin,
            q_start=state.q,
            limit_height=False,
        )
        q = result.q
        if state.q is not None and np.dot(q[0, 3:7], state.q[3:7]) < 0:
            q[:, 3:7] *= -1.0
        stance = plan.stance[new]
        number = plan.index[new]
        anchors = np.stack([plan.anchor(f, number[:, f]) for f in range(2)], axis=1)  # (n, 2, 3)
        for f in range(2):
            last = int(number[-1, f])  # the stance in progress, or the one the swing left
            frozen = state.anchors[f]
            for s in range(int(plan.first[f]), last + 1):
                frozen.setdefault(s, plan.anchor(f, s).copy())
            for s in [s for s in frozen if s < last - 4]:
                del frozen[s]
            state.swings[f] = None
            if not stance[-1, f]:
                shape = float(smoothstep(np.array(plan.progress[m + n - 1, f])))
                a0, a1 = plan.anchor(f, last), plan.anchor(f, last + 1)
                state.swings[f] = (last, a0 + (a1 - a0) * shape, shape, a1.copy())
        keep = slice(max(0, m + n - self.context_frames), m + n)
        state.context = {
            "times": times_w[keep],
            "body": body_w[keep],
            "controls": controls_w[keep],
            "phase": phase_w[keep],
            "period": np.concatenate([ctx["period"], period])[keep] if ctx else period[keep],
        }
        state.frame = k0 + n
        state.phase = float(phase[n - 1])
        state.moving = bool(moving[n - 1])
        state.phi_stop = None if np.isnan(stops[n - 1]) else float(stops[n - 1])
        state.q = q[-1].copy()
        bad = result.ik_residual.max(axis=1) > 1e-3
        if bad.any():
            log.debug("leg IK missed its targets at %d of %d frames", int(bad.sum()), n)
        return FrameBlock(
            times=times[:n],
            configurations=q,
            root=body[:n],
            controls=controls[:n],
            phase=phase[:n],
            contacts=stance.copy(),
            stance_index=number.copy(),
            anchors=anchors,
            ik_residual=result.ik_residual,
        )
