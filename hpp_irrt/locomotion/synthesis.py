"""Whole-body frames from a root motion and per-frame gait quantities.

This is the part shared by the gait sample generator (one constant control) and the
locomotion controller (gait quantities interpolated from the samples):

1. **Footsteps.** Foot ``f`` (0 left, 1 right) has the phase offset ``o_f`` (1/2, 0); with
   ``u = φ − o_f``, stance number ``n = ⌊u⌋`` and ``r = u − n``, the foot is in stance when
   ``r < β`` (duty factor). Normalised stance time ``σ = r/β``, swing time
   ``τ = (r − β)/(1 − β)``. Stance ``n`` is anchored on the floor at the body pose at its
   mid-stance time ``t_m`` (phase ``n + o_f + β/2``) composed with the foot offset
   ``(dx, dy, dψ)``: ``anchor = B(t_m) ∘ offset`` — the anchor is fixed in the world for the
   whole stance, which is what keeps the foot from sliding. When the motion starts or ends
   at rest, stances around the first and last frames are anchored at the rest pose.
2. **Foot poses.** A foot with anchor ``(x, y, ψ)`` and pitch ``p`` (rad, > 0 toes up)
   rotates about its heel when ``p > 0`` and about its toe when ``p < 0``; the pivot stays on
   the floor: ``o = P − R·c`` with ``R = Rz(ψ)·R_BM·Rz(p)`` (model ``z`` is the foot's lateral
   axis), ``c`` the pivot in the foot frame and ``P`` its floor point. In stance,
   ``p = p_hs·(1 − S(σ/σ₁))`` during the heel rocker, 0 while flat, ``p_to·((σ − σ₂)/(1 − σ₂))²``
   after heel-off. In swing the ankle goes from its lift-off to its touch-down position with
   the profile ``m(τ) = S(τ) = 3τ² − 2τ³`` horizontally (peak speed 1.5× the mean), plus a lift
   ``h·sin²(π·τ^0.8)`` vertically; the pitch goes from ``p_to`` to ``p_hs`` along
   ``S((τ − 0.25)/0.75)`` (the foot hangs toes-down in early swing), raised where needed to
   keep the toe ``c·sin(πτ)`` above the floor; the heading follows ``m(τ)``. The swing foot
   is pushed sideways where it would pass closer than a foot's width to the stance foot
   (:func:`keep_feet_apart`).
3. **Pelvis.** ``M_pelvis = M_B · (t, exp(r)) · R_BM`` from the pelvis offset ``(t, r)`` in the
   body frame. Its height is limited so that the stance feet stay within
   ``margin·(thigh + shank)`` of their hips (:func:`pelvis_height_bound`); swing feet out of
   reach are lifted instead (:func:`lift_swing_targets`), as a folding knee would.
4. **Legs** by inverse kinematics (:class:`hpp_irrt.locomotion.ik.LegIK`) on the foot targets;
   the upper body takes the reference joint angles.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from .human import R_BODY_MODEL, FootGeometry, HumanModel
from .ik import LegIK

log = logging.getLogger(__name__)

#: Phase offset of the left and right foot (the right heel strikes at integer phases).
FOOT_PHASE_OFFSET = np.array([0.5, 0.0])
#: End of the heel rocker and start of the heel rise, in normalised stance time.
HEEL_ROCKER_END = 0.12
HEEL_RISE_START = 0.6
#: Fraction of the swing before the foot starts pitching from toe-off to heel-strike.
SWING_PITCH_DELAY = 0.25


@dataclass
class GaitFrames:
    """Per-frame gait quantities (F frames); see the module docstring for the symbols."""

    phase: np.ndarray  # (F,) cycles, non-decreasing
    duty: np.ndarray  # (F,)
    pelvis: np.ndarray  # (F, 6) pelvis offset (dx, dy, z, rx, ry, rz) in the body frame
    joints: np.ndarray  # (F, 36) reference joint angles (upper body used, legs = IK guess)
    foot_offset: np.ndarray  # (F, 2, 3) mid-stance anchor offsets (dx, dy, dψ)
    heel_strike_pitch: np.ndarray  # (F,)
    toe_off_pitch: np.ndarray  # (F,)
    swing_lift: np.ndarray  # (F,)


@dataclass
class FootPlan:
    """Stance/swing state of both feet at every frame and the anchors of all stances."""

    stance: np.ndarray  # (F, 2) bool
    index: np.ndarray  # (F, 2) stance number n (current stance, or last one in swing)
    progress: np.ndarray  # (F, 2) σ in stance, τ in swing, in [0, 1)
    first: np.ndarray  # (2,) stance number of anchors[f][0]
    anchors: list[np.ndarray] = field(default_factory=list)  # per foot (N_f, 3): x, y, ψ
    touchdown: list[np.ndarray] = field(default_factory=list)  # per foot (N_f,) times (s)
    liftoff: list[np.ndarray] = field(default_factory=list)  # per foot (N_f,) times (s)

    def anchor(self, foot: int, n: np.ndarray) -> np.ndarray:
        return self.anchors[foot][np.asarray(n) - self.first[foot]]


def smoothstep(x: np.ndarray) -> np.ndarray:
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


def rot_z(angle: np.ndarray) -> np.ndarray:
    """Rotations about the world z axis, ``(..., 3, 3)``."""
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros(np.shape(angle) + (3, 3))
    out[..., 0, 0], out[..., 0, 1] = c, -s
    out[..., 1, 0], out[..., 1, 1] = s, c
    out[..., 2, 2] = 1.0
    return out


def body_poses(body: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World rotation and translation of body frames ``(x, y, θ)``: ``(F,3,3), (F,3)``."""
    body = np.asarray(body, dtype=float)
    t = np.zeros((body.shape[0], 3))
    t[:, :2] = body[:, :2]
    return rot_z(body[:, 2]), t


# ---------------------------------------------------------------------------- footsteps
def plan_footsteps(
    times: np.ndarray,
    body: np.ndarray,
    frames: GaitFrames,
    rest_start: float | None = None,
    rest_end: float | None = None,
) -> FootPlan:
    """Stance/swing state of each foot and the world anchors of their stances.

    ``body`` holds the root poses ``(x, y, θ)`` (θ unwrapped) at ``times``. Stances are
    anchored at the body pose of their mid-stance time; with ``rest_start`` a stance whose
    mid-stance comes before it, or that contains it, is anchored at the body pose at that
    time; with ``rest_end`` a stance whose mid-stance comes after it is anchored there.
    """
    times = np.asarray(times, dtype=float)
    nf = times.size
    # Strictly increasing copy of the phase for interpolation (frozen phases at the end).
    phase_x = frames.phase + np.arange(nf) * 1e-12
    stance = np.zeros((nf, 2), dtype=bool)
    index = np.zeros((nf, 2), dtype=int)
    progress = np.zeros((nf, 2))
    first = np.zeros(2, dtype=int)
    anchors, touchdown, liftoff = [], [], []
    duty = frames.duty
    for f in range(2):
        u = frames.phase - FOOT_PHASE_OFFSET[f]
        n = np.floor(u).astype(int)
        r = u - n
        st = r < duty
        stance[:, f] = st
        index[:, f] = n
        progress[:, f] = np.where(st, r / duty, (r - duty) / (1.0 - duty))
        ns = np.arange(n.min(), n.max() + 2)
        first[f] = ns[0]
        td_phase = ns + FOOT_PHASE_OFFSET[f]
        duty_n = np.interp(td_phase, phase_x, duty)
        lo_phase = td_phase + duty_n
        mid_phase = td_phase + 0.5 * duty_n
        t_td = np.interp(td_phase, phase_x, times)
        t_lo = np.interp(lo_phase, phase_x, times)
        t_mid = np.interp(mid_phase, phase_x, times)
        if rest_start is not None:
            t_mid = np.where((t_mid < rest_start) | (t_td <= rest_start), rest_start, t_mid)
            t_mid = np.maximum(t_mid, rest_start)
        if rest_end is not None:
            t_mid = np.minimum(t_mid, rest_end)
        bx = np.interp(t_mid, times, body[:, 0])
        by = np.interp(t_mid, times, body[:, 1])
        bt = np.interp(t_mid, times, body[:, 2])
        off = np.stack([np.interp(t_mid, times, frames.foot_offset[:, f, k]) for k in range(3)], -1)
        c, s = np.cos(bt), np.sin(bt)
        a = np.stack(
            [
                bx + c * off[:, 0] - s * off[:, 1],
                by + s * off[:, 0] + c * off[:, 1],
                bt + off[:, 2],
            ],
            axis=-1,
        )
        anchors.append(a)
        touchdown.append(t_td)
        liftoff.append(t_lo)
    return FootPlan(stance, index, progress, first, anchors, touchdown, liftoff)


def stance_pitch(sigma: np.ndarray, p_hs: np.ndarray, p_to: np.ndarray) -> np.ndarray:
    """Foot pitch during stance (rad) at normalised stance time ``σ``."""
    sigma = np.asarray(sigma, dtype=float)
    heel = p_hs * (1.0 - smoothstep(sigma / HEEL_ROCKER_END))
    rise = np.clip((sigma - HEEL_RISE_START) / (1.0 - HEEL_RISE_START), 0.0, 1.0)
    return np.where(sigma < HEEL_ROCKER_END, heel, p_to * rise**2)


def foot_poses(
    anchor: np.ndarray, pitch: np.ndarray, foot: FootGeometry
) -> tuple[np.ndarray, np.ndarray]:
    """Foot frame poses ``(R (n,3,3), o (n,3))`` for anchors ``(n, 3)`` and pitches ``(n,)``."""
    anchor = np.asarray(anchor, dtype=float).reshape(-1, 3)
    pitch = np.broadcast_to(np.asarray(pitch, dtype=float), anchor.shape[:1])
    r_flat = rot_z(anchor[:, 2]) @ R_BODY_MODEL
    r = r_flat @ rot_z(pitch)  # model z is the foot's lateral axis
    pivot = np.where((pitch > 0)[:, None], foot.heel, foot.toe)
    o_flat = np.stack([anchor[:, 0], anchor[:, 1], np.full(anchor.shape[0], foot.ankle_height)], -1)
    floor_point = o_flat + np.einsum("nij,nj->ni", r_flat, pivot)
    o = floor_point - np.einsum("nij,nj->ni", r, pivot)
    return r, o


def _toe_clearance_pitch(
    ankle_z: np.ndarray, clearance: np.ndarray, foot: FootGeometry
) -> np.ndarray:
    """Smallest pitch keeping the toe ``clearance`` above the floor for an ankle at height
    ``ankle_z``: ``z + t_x·sin p + t_y·cos p ≥ c`` ⇔ ``p ≥ δ + asin((c − z)/A)``, with
    ``A = ‖(t_x, t_y)‖`` and ``δ = atan2(−t_y, t_x)``."""
    tx, ty = float(foot.toe[0]), float(foot.toe[1])
    amp = np.hypot(tx, ty)
    delta = np.arctan2(-ty, tx)
    return delta + np.arcsin(np.clip((clearance - ankle_z) / amp, -1.0, 1.0))


def foot_targets(
    plan: FootPlan,
    frames: GaitFrames,
    foot: FootGeometry,
    min_lift_ratio: float = 0.35,
    min_lift_cap: float = 0.025,
    toe_clearance: float = 0.015,
    min_gap: float = 0.14,
) -> tuple[np.ndarray, np.ndarray]:
    """World poses of both foot frames at every frame: ``R (F,2,3,3)``, ``o (F,2,3)``.

    The swing lift is at least ``min(min_lift_ratio·d, min_lift_cap)`` for a step of length
    ``d`` (m, plus 0.15 m per radian of heading change) so that small steps near rest lift
    the foot instead of sliding it; ``toe_clearance`` (m, at most the lift) is the toe's
    clearance at mid-swing; the swing foot keeps its sole line ``min_gap`` (m) from the
    stance foot's (:func:`keep_feet_apart`).
    """
    nf = frames.phase.size
    rot = np.zeros((nf, 2, 3, 3))
    pos = np.zeros((nf, 2, 3))
    p_hs, p_to = frames.heel_strike_pitch, frames.toe_off_pitch
    for f in range(2):
        st = plan.stance[:, f]
        n = plan.index[:, f]
        x = plan.progress[:, f]
        # Stance frames.
        if st.any():
            a = plan.anchor(f, n[st])
            r, o = foot_poses(a, stance_pitch(x[st], p_hs[st], p_to[st]), foot)
            rot[st, f], pos[st, f] = r, o
        sw = ~st
        if sw.any():
            a0 = plan.anchor(f, n[sw])
            a1 = plan.anchor(f, n[sw] + 1)
            _, o0 = foot_poses(a0, p_to[sw], foot)
            _, o1 = foot_poses(a1, p_hs[sw], foot)
            tau = x[sw]
            m = smoothstep(tau)[:, None]
            d = np.linalg.norm(o1[:, :2] - o0[:, :2], axis=1) + 0.15 * np.abs(a1[:, 2] - a0[:, 2])
            lift = np.maximum(frames.swing_lift[sw], np.minimum(min_lift_ratio * d, min_lift_cap))
            o = o0 + (o1 - o0) * m
            o[:, 2] += lift * np.sin(np.pi * tau**0.8) ** 2
            psi = a0[:, 2] + (a1[:, 2] - a0[:, 2]) * m[:, 0]
            pitch = p_to[sw] + (p_hs[sw] - p_to[sw]) * smoothstep(
                (tau - SWING_PITCH_DELAY) / (1 - SWING_PITCH_DELAY)
            )
            clearance = np.minimum(toe_clearance, lift) * np.sin(np.pi * tau)
            pitch = np.maximum(pitch, _toe_clearance_pitch(o[:, 2], clearance, foot))
            rot[sw, f] = rot_z(psi) @ R_BODY_MODEL @ rot_z(pitch)
            pos[sw, f] = o
    return rot, keep_feet_apart(rot, pos, plan, foot, min_gap)


def _sole_line(rot: np.ndarray, pos: np.ndarray, foot: FootGeometry, n: int = 6) -> np.ndarray:
    """Horizontal positions of ``n`` points from heel to toe on the sole, ``(F, n, 2)``."""
    s = np.linspace(0.0, 1.0, n)[:, None]
    local = (1.0 - s) * foot.heel + s * foot.toe
    return (np.einsum("fij,nj->fni", rot, local) + pos[:, None, :])[..., :2]


def keep_feet_apart(
    rot: np.ndarray, pos: np.ndarray, plan: FootPlan, foot: FootGeometry, min_gap: float
) -> np.ndarray:
    """Swing ankles pushed sideways, away from the stance foot, where the two sole lines
    (heel to toe) come closer than ``min_gap`` (m): by ``(min_gap − d)·sqrt(sin πτ)``, so
    the push vanishes at lift-off and touch-down; ``pos`` is modified and returned."""
    for f in range(2):
        g = 1 - f
        sel = ~plan.stance[:, f] & plan.stance[:, g]
        if not sel.any():
            continue
        a = _sole_line(rot[sel, f], pos[sel, f], foot)  # swing
        b = _sole_line(rot[sel, g], pos[sel, g], foot)  # stance
        diff = a[:, :, None, :] - b[:, None, :, :]
        dist = np.linalg.norm(diff, axis=3).reshape(a.shape[0], -1)
        k = np.argmin(dist, axis=1)
        d = dist[np.arange(k.size), k]
        push = np.maximum(min_gap - d, 0.0) * np.sqrt(np.sin(np.pi * plan.progress[sel, f]))
        if not np.any(push > 0):
            continue
        direction = diff.reshape(a.shape[0], -1, 2)[np.arange(k.size), k]
        # Degenerate (touching) lines: push along the stance foot's outward lateral axis.
        lateral = rot[sel, g][:, :2, 2] * (1.0 if g == 0 else -1.0)  # model z = right
        norm = np.linalg.norm(direction, axis=1, keepdims=True)
        direction = np.where(norm > 1e-6, direction / np.maximum(norm, 1e-12), lateral)
        pos[sel, f, :2] += push[:, None] * direction
    return pos


# ---------------------------------------------------------------------------- pelvis
def pelvis_poses(body: np.ndarray, pelvis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World poses of the pelvis link ``(R (F,3,3), t (F,3))`` (``R`` includes ``R_BM``)."""
    rb, tb = body_poses(body)
    r_off = np.array([pin.exp3(np.asarray(v, dtype=float)) for v in pelvis[:, 3:]])
    r = rb @ r_off @ R_BODY_MODEL
    t = tb + np.einsum("nij,nj->ni", rb, pelvis[:, :3])
    return r, t


def _hip_positions(
    human: HumanModel, pelvis_rot: np.ndarray, pelvis_pos: np.ndarray, f: int
) -> np.ndarray:
    return pelvis_pos + np.einsum("nij,j->ni", pelvis_rot, human.hip_offsets[f])


def pelvis_height_bound(
    human: HumanModel,
    pelvis_rot: np.ndarray,
    pelvis_pos: np.ndarray,
    foot_pos: np.ndarray,
    margin: float,
    stance: np.ndarray | None = None,
) -> np.ndarray:
    """Highest pelvis height (m) keeping the ankles of the stance feet (``stance (F, 2)``,
    default both) within ``margin·leg_length`` of their hips, for pelvis orientations and
    horizontal positions given (their ``z`` is ignored):
    ``z ≤ min_f (o_f,z + sqrt(r² − d_f²) − (R·h_f)_z)``, ``d_f`` the horizontal hip-ankle
    distance. An ankle horizontally out of reach gives ``z ≤ o_z − (R·h)_z``."""
    reach = margin * human.leg_length
    bound = np.full(pelvis_pos.shape[0], np.inf)
    flat = pelvis_pos.copy()
    flat[:, 2] = 0.0
    for f in range(2):
        hip = _hip_positions(human, pelvis_rot, flat, f)
        d = np.linalg.norm(hip[:, :2] - foot_pos[:, f, :2], axis=1)
        z = foot_pos[:, f, 2] + np.sqrt(np.maximum(reach**2 - d**2, 0.0)) - hip[:, 2]
        if stance is not None:
            z = np.where(stance[:, f], z, np.inf)
        bound = np.minimum(bound, z)
    return bound


def lift_swing_targets(
    human: HumanModel,
    pelvis_rot: np.ndarray,
    pelvis_pos: np.ndarray,
    foot_pos: np.ndarray,
    swing: np.ndarray,
    margin: float,
) -> np.ndarray:
    """Swing ankle targets raised where they are out of the leg's reach (the knee folds and
    the foot lifts): ``z ≥ hip_z − sqrt(r² − d²)``; ``foot_pos`` is modified and returned."""
    reach = margin * human.leg_length
    for f in range(2):
        hip = _hip_positions(human, pelvis_rot, pelvis_pos, f)
        d = np.linalg.norm(hip[:, :2] - foot_pos[:, f, :2], axis=1)
        zmin = hip[:, 2] - np.sqrt(np.maximum(reach**2 - d**2, 0.0))
        foot_pos[:, f, 2] = np.where(
            swing[:, f], np.maximum(foot_pos[:, f, 2], zmin), foot_pos[:, f, 2]
        )
    return foot_pos


def limit_pelvis_height(
    z: np.ndarray, bound: np.ndarray, dt: float, window: float = 0.25
) -> np.ndarray:
    """``z`` lowered wherever it exceeds ``bound``, smoothly: the excess is dilated over
    ``window`` seconds and smoothed with a Gaussian of ``window/4`` s, then a hard minimum
    guarantees ``z ≤ bound``."""
    excess = np.maximum(z - bound, 0.0)
    if not np.any(excess > 0):
        return z
    half = max(1, int(round(0.5 * window / dt)))
    padded = np.pad(excess, half, mode="edge")
    dilated = np.lib.stride_tricks.sliding_window_view(padded, 2 * half + 1).max(axis=1)
    sigma = max(1.0, 0.25 * window / dt)
    k = np.arange(-3 * int(np.ceil(sigma)), 3 * int(np.ceil(sigma)) + 1)
    kernel = np.exp(-0.5 * (k / sigma) ** 2)
    kernel /= kernel.sum()
    smooth = np.convolve(np.pad(dilated, k.size // 2, mode="edge"), kernel, mode="valid")
    return np.minimum(z - smooth, bound)


# ---------------------------------------------------------------------------- whole body
@dataclass
class SynthesisResult:
    q: np.ndarray  # (F, nq)
    plan: FootPlan
    foot_rotations: np.ndarray  # (F, 2, 3, 3)
    foot_positions: np.ndarray  # (F, 2, 3)
    ik_residual: np.ndarray  # (F, 2) norm of the 6-D foot error


def synthesize(
    human: HumanModel,
    ik: LegIK,
    times: np.ndarray,
    body: np.ndarray,
    frames: GaitFrames,
    plan: FootPlan,
    reach_margin: float,
    q_start: np.ndarray | None = None,
    limit_height: bool = True,
) -> SynthesisResult:
    """Whole-body configurations for every frame (see the module docstring)."""
    foot_rot, foot_pos = foot_targets(plan, frames, human.foot)
    r_pel, t_pel = pelvis_poses(body, frames.pelvis)
    if limit_height:
        bound = pelvis_height_bound(human, r_pel, t_pel, foot_pos, reach_margin, plan.stance)
        dt = float(np.median(np.diff(times))) if times.size > 1 else 1.0 / 30.0
        t_pel[:, 2] = limit_pelvis_height(t_pel[:, 2], bound, dt)
    foot_pos = lift_swing_targets(human, r_pel, t_pel, foot_pos, ~plan.stance, reach_margin)
    nf = times.size
    model = human.model
    q_all = np.zeros((nf, model.nq))
    residual = np.zeros((nf, 2))
    q = pin.neutral(model) if q_start is None else q_start.copy()
    legs = human.leg_q.reshape(-1)
    if q_start is None:
        q[human.actuated_q] = frames.joints[0]
    quat_prev = None
    for k in range(nf):
        xyzquat = pin.SE3ToXYZQUAT(pin.SE3(r_pel[k], t_pel[k]))
        if quat_prev is not None and np.dot(xyzquat[3:], quat_prev) < 0:
            xyzquat[3:] *= -1.0  # keep the quaternion sign continuous
        quat_prev = xyzquat[3:]
        q[:7] = xyzquat
        leg_guess = q[legs].copy()
        q[human.actuated_q] = frames.joints[k]
        q[legs] = leg_guess
        targets = [pin.SE3(foot_rot[k, f], foot_pos[k, f]) for f in range(2)]
        q, res = ik.solve(q, targets)
        q_all[k] = q
        residual[k] = res
    return SynthesisResult(q_all, plan, foot_rot, foot_pos, residual)
