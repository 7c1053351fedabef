"""Procedural walking model (after Boulic, Magnenat-Thalmann & Thalmann 1990).

A gait is characterised by its control ``c = (v, ω, v_l)``: forward speed ``v`` (m/s,
negative backwards), turning rate ``ω`` (rad/s, positive to the left) and lateral speed
``v_l`` (m/s, positive to the left), all in the body frame and constant over the cycle.

Timing (Boulic 1990, normalised by the leg length ``Ht = thigh + shank``, 0.879 m for
``human.urdf``):

* relative velocity ``RV = v_e / Ht`` with the *stepping speed*
  ``v_e = sqrt(v² + (k_l·v_l)² + (r_t·ω)²)`` (``k_l``: side steps need more steps,
  ``r_t``: equivalent radius of a turn on the spot; pure forward walking gives ``v_e = |v|``);
* relative cycle length ``RLc = 1.346·sqrt(RV)``, cycle duration ``Dc = RLc / RV``
  (s), clipped to ``[min_period, max_period]`` (slow walking and stepping in place keep a
  finite cadence);
* support (stance) duration ``Ds = 0.752·Dc − 0.143`` (s), i.e. the duty factor
  ``β = Ds / Dc``; double support lasts ``(β − 1/2)·Dc`` per half cycle.

Phase ``φ`` (cycles): the right heel strikes at ``φ = 0``, the left at ``φ = 1/2``; the right
foot is in stance for ``φ mod 1 < β``. Mid-stance of the right foot is ``φ_ms = β/2``.

Motion curves over the phase (amplitudes in m and rad, scaled by the walking intensity
``a_f = clip(|v|/v_ref, 0, 1.2)`` for what follows the legs' forward swing, by the
stepping intensity ``a_s = min(1, v_e/v_onset)`` for what follows the weight transfer,
so that everything vanishes when standing):

* pelvis in the body frame: lateral sway towards the stance foot ``y = −A_s·cos 2π(φ − φ_ms)``,
  rotation (yaw) ``A_r·cos 2πφ`` (right hip forward at right heel strike), list (roll)
  ``−A_l·cos 2π(φ − φ_ms)`` (the swing side drops), tilt (pitch) forward lean plus
  ``A_t·cos 4π(φ − φ_ms)``; turning adds a lean into the turn ``−atan(v·ω/g)`` and a yaw
  anticipation ``ω·τ`` (pelvis, thorax and head lead the turn by ``τ`` seconds);
* spine: lumbar flexion keeps the trunk at a speed-dependent forward lean, the thorax
  counter-rotates against the pelvis, the neck keeps the head level and facing the
  (anticipated) walking direction;
* arms swing opposite to the legs (shoulder flexion ``±A_a·cos 2πφ``), elbows flex more
  when the arm is forward.

The legs are not given as joint curves: the feet are placed on the floor (mid-stance anchor
below the hip, heel and toe rockers with pitch angles given here, swing lift) and the leg
joints follow by inverse kinematics (:mod:`hpp_irrt.locomotion.synthesis`), which keeps the
stance feet fixed on the floor. The pelvis height is the highest that keeps every foot
target within reach (:func:`hpp_irrt.locomotion.synthesis.pelvis_height_bound`), low-passed
over the cycle: the vertical bob (highest at mid-stance, lowest in double support) emerges
from the legs' geometry, as in the inverted-pendulum model of walking.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .human import HumanModel

GRAVITY = 9.81  # m/s²


@dataclass(frozen=True)
class GaitModelParameters:
    """Parameters of the procedural gait; every default is documented in metres, seconds and
    radians. The defaults follow Boulic 1990 and the usual gait-analysis figures at the
    preferred speed (1.3 m/s)."""

    #: Boulic's relative cycle length gain: ``RLc = 1.346·sqrt(RV)``.
    cycle_length_gain: float = 1.346
    #: Boulic's support duration ``Ds = support_slope·Dc − support_offset`` (s).
    support_slope: float = 0.752
    support_offset: float = 0.143
    #: Cycle duration bounds (s): fast walking, and slow walking / stepping in place.
    min_period: float = 0.9
    max_period: float = 1.3
    #: Equivalent radius (m) of a turn on the spot in the stepping speed.
    turn_radius: float = 0.5
    #: Weight of the lateral speed in the stepping speed.
    lateral_gain: float = 1.5
    #: Reference (preferred) walking speed (m/s) at which amplitudes reach their nominal value.
    reference_speed: float = 1.3
    #: Stepping speed (m/s) above which the weight-transfer amplitudes are nominal.
    onset_speed: float = 0.3
    #: Lateral distance between the two feet's ankles at mid-stance (m).
    step_width: float = 0.17
    #: Extra step width per metre of lateral displacement per stance (side steps): with a gain
    #: of 1 the feet come back to ``step_width`` apart in the narrow double support.
    lateral_width_gain: float = 1.0
    #: Extra step width per radian of heading change per step (turns), so that the toes of
    #: the two feet do not meet when the body turns between them.
    turn_width_gain: float = 0.15
    #: Lead of the stance anchor over the mid-stance body position, per m/s of forward
    #: speed (s): the body passes over the foot slightly before mid-stance.
    anchor_lead: float = 0.07
    #: Toe-out angle of each foot (rad).
    toe_out: float = 0.06
    #: Ankle lift of the swing foot above its straight interpolation (m), at v_ref and at rest.
    swing_lift: float = 0.035
    swing_lift_min: float = 0.02
    #: Foot pitch at heel strike (toes up) and at toe-off (heel up), at v_ref (rad).
    heel_strike_pitch: float = 0.30
    toe_off_pitch: float = 0.9
    #: Harmonics (per cycle) kept in the pelvis height, which otherwise follows the legs'
    #: reach (the vertical bob emerges from it: highest at mid-stance).
    height_harmonics: int = 8
    #: Pelvis motion amplitudes at v_ref: lateral sway (m), rotation, list and tilt (rad).
    lateral_sway: float = 0.03
    pelvis_rotation: float = 0.08
    pelvis_list: float = 0.05
    pelvis_tilt: float = 0.015
    #: Trunk forward lean (rad): base + gain·|v|.
    trunk_lean: float = 0.03
    trunk_lean_gain: float = 0.04
    #: Lean into lateral motion (rad per m/s of v_l).
    lateral_lean: float = 0.15
    #: Fraction of the physical lean into turns ``atan(v·ω/g)``.
    turn_lean: float = 1.0
    #: Yaw anticipation of turns (s): pelvis, thorax, head.
    pelvis_anticipation: float = 0.10
    thorax_anticipation: float = 0.10
    head_anticipation: float = 0.15
    #: Arm swing (rad) at v_ref, elbow flexion base and swing-dependent part, abduction.
    arm_swing: float = 0.30
    elbow_flexion: float = 0.25
    elbow_swing: float = 0.25
    shoulder_abduction: float = 0.10
    #: Fraction of the leg length a leg may be stretched to (keeps the knees off the
    #: singular straight pose, min knee flexion ``2·acos(margin)``).
    reach_margin: float = 0.995
    #: Acceleration limits of the body-frame controls (m/s², rad/s²) and the centripetal
    #: acceleration limit ``|v·ω|`` (m/s²), used by PATH_TO_TRAJ.
    forward_acceleration: float = 0.8
    lateral_acceleration: float = 0.6
    angular_acceleration: float = 1.5
    centripetal_acceleration: float = 1.2


@dataclass(frozen=True)
class GaitCycle:
    """Scalars of one gait cycle at a constant control (see the module docstring)."""

    control: np.ndarray  # (3,) v (m/s), ω (rad/s), v_l (m/s)
    period: float  # s
    duty: float  # stance fraction of each foot
    foot_offset: np.ndarray  # (2, 3) mid-stance anchor (dx, dy, dψ) in the body frame
    heel_strike_pitch: float  # rad, > 0 toes up (forward walking)
    toe_off_pitch: float  # rad, < 0 heel up (forward walking)
    swing_lift: float  # m
    stepping_speed: float  # v_e, m/s
    forward_intensity: float  # a_f
    step_intensity: float  # a_s


class ProceduralGait:
    """The Boulic-style model: cycle scalars, pelvis and upper-body curves for a control."""

    def __init__(self, human: HumanModel, params: GaitModelParameters | None = None) -> None:
        self.human = human
        self.params = params if params is not None else GaitModelParameters()
        j = human.actuated_index
        self._idx = {
            name: j(name)
            for name in (
                "middle_lumbar_Z",
                "middle_lumbar_X",
                "middle_thoracic_Y",
                "middle_cervical_Z",
                "middle_cervical_X",
                "middle_cervical_Y",
                "left_shoulder_Z",
                "right_shoulder_Z",
                "left_shoulder_X",
                "right_shoulder_X",
                "left_elbow_Z",
                "right_elbow_Z",
            )
        }

    # ------------------------------------------------------------------ timing
    def cycle(self, control: np.ndarray) -> GaitCycle:
        p = self.params
        v, w, vl = (float(x) for x in control)
        ht = self.human.leg_length
        ve = float(np.sqrt(v**2 + (p.lateral_gain * vl) ** 2 + (p.turn_radius * w) ** 2))
        period = p.cycle_length_gain / np.sqrt(ve / ht) if ve > 1e-9 else np.inf
        period = float(np.clip(period, p.min_period, p.max_period))
        duty = p.support_slope - p.support_offset / period
        a_f = float(np.clip(abs(v) / p.reference_speed, 0.0, 1.2))
        a_s = float(min(1.0, ve / p.onset_speed))
        f = float(np.clip(v / p.reference_speed, -0.6, 1.2))
        back = 0.6 if f < 0 else 1.0
        width = (
            p.step_width
            + p.lateral_width_gain * abs(vl) * duty * period
            + p.turn_width_gain * abs(w) * 0.5 * period
        )
        dx = -p.anchor_lead * v
        offset = np.array(
            [[dx, 0.5 * width, p.toe_out * a_f], [dx, -0.5 * width, -p.toe_out * a_f]]
        )
        lift = (
            p.swing_lift_min + (p.swing_lift - p.swing_lift_min) * min(ve / p.reference_speed, 1.2)
        ) * a_s
        return GaitCycle(
            control=np.array([v, w, vl], dtype=float),
            period=period,
            duty=float(duty),
            foot_offset=offset,
            heel_strike_pitch=p.heel_strike_pitch * f * back,
            toe_off_pitch=-p.toe_off_pitch * f * back,
            swing_lift=float(lift),
            stepping_speed=ve,
            forward_intensity=a_f,
            step_intensity=a_s,
        )

    # ------------------------------------------------------------------ curves
    def _components(self, cycle: GaitCycle, phase: np.ndarray) -> dict[str, np.ndarray]:
        p = self.params
        v, w, vl = cycle.control
        phi = np.asarray(phase, dtype=float).reshape(-1)
        ms = 0.5 * cycle.duty
        a_f, a_s = cycle.forward_intensity, cycle.step_intensity
        sv = float(np.clip(v / 0.25, -1.0, 1.0))
        c1 = np.cos(2 * np.pi * (phi - ms))
        c2 = np.cos(4 * np.pi * (phi - ms))
        sway = p.lateral_sway * a_s * (1.0 - 0.4 * min(a_f, 1.0))
        lean = (p.trunk_lean + p.trunk_lean_gain * max(v, 0.0)) * a_s
        return {
            "phi": phi,
            "sway": -sway * c1,
            "list": -p.pelvis_list * a_s * c1,
            "lean_roll": np.full(
                phi.shape, -p.turn_lean * np.arctan(v * w / GRAVITY) - p.lateral_lean * vl
            ),
            "tilt": 0.5 * lean + p.pelvis_tilt * a_f * c2,
            "rotation": p.pelvis_rotation * a_f * sv * np.cos(2 * np.pi * phi),
            "anticipation": np.full(phi.shape, w * p.pelvis_anticipation),
            "lean": np.full(phi.shape, lean),
            "arm": p.arm_swing * a_f * sv * np.cos(2 * np.pi * phi),
        }

    def pelvis(self, cycle: GaitCycle, phase: np.ndarray) -> np.ndarray:
        """Pelvis offset ``(dx, dy, z − z0, rx, ry, rz)`` in the body frame, ``(n, 6)``.

        The base height ``z0`` is added later (reach-limited); rotations form a rotation
        vector (small angles) in body axes: ``rx`` roll, ``ry`` pitch (forward > 0), ``rz`` yaw.
        """
        c = self._components(cycle, phase)
        out = np.zeros((c["phi"].size, 6))
        out[:, 1] = c["sway"]
        out[:, 3] = c["list"] + c["lean_roll"]
        out[:, 4] = c["tilt"]
        out[:, 5] = c["rotation"] + c["anticipation"]
        return out

    def joints(self, cycle: GaitCycle, phase: np.ndarray) -> np.ndarray:
        """Upper-body joint angles over the phase, ``(n, 36)`` (legs left at zero)."""
        p = self.params
        w = cycle.control[1]
        c = self._components(cycle, phase)
        a_f, a_s = cycle.forward_intensity, cycle.step_intensity
        q = np.zeros((c["phi"].size, len(self.human.actuated_names)))
        i = self._idx
        # Trunk: steady forward lean whatever the pelvis tilt; upright against the list.
        q[:, i["middle_lumbar_Z"]] = c["lean"] - c["tilt"]
        q[:, i["middle_lumbar_X"]] = -0.7 * c["list"]
        # Thorax counter-rotates against the pelvis and leads turns.
        thorax = -0.6 * c["rotation"] + w * p.thorax_anticipation
        q[:, i["middle_thoracic_Y"]] = thorax
        # Head level, looking towards the anticipated heading.
        q[:, i["middle_cervical_Z"]] = -c["lean"] + 0.05 * a_s
        q[:, i["middle_cervical_X"]] = -(c["list"] + c["lean_roll"] + q[:, i["middle_lumbar_X"]])
        q[:, i["middle_cervical_Y"]] = -(c["rotation"] + thorax) + w * p.head_anticipation
        # Arms swing opposite to the legs (left arm forward at right heel strike).
        swing = c["arm"]
        q[:, i["left_shoulder_Z"]] = swing + 0.05 * a_s
        q[:, i["right_shoulder_Z"]] = -swing + 0.05 * a_s
        q[:, i["left_shoulder_X"]] = p.shoulder_abduction
        q[:, i["right_shoulder_X"]] = p.shoulder_abduction
        base = p.elbow_flexion + 0.1 * a_f
        q[:, i["left_elbow_Z"]] = base + p.elbow_swing * np.maximum(swing, 0.0)
        q[:, i["right_elbow_Z"]] = base + p.elbow_swing * np.maximum(-swing, 0.0)
        return np.clip(q, self.human.joint_lower, self.human.joint_upper)
