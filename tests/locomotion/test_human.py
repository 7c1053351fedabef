"""The human model: loading, bad files, and the flexion signs the gait curves rely on."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from hpp_irrt.errors import HppIrrtError
from hpp_irrt.locomotion import HumanModel, HumanModelError
from hpp_irrt.locomotion.human import R_BODY_MODEL


def frame_position(human: HumanModel, q: np.ndarray, frame: str) -> np.ndarray:
    data = human.model.createData()
    pin.framesForwardKinematics(human.model, data, q)
    return data.oMf[human.model.getFrameId(frame)].translation.copy()


def test_model_indices(human):
    assert human.model.nq == 43 and human.model.nv == 42
    assert len(human.actuated_names) == 36
    assert human.leg_q.shape == (2, 6)
    assert human.actuated_names[human.leg_actuated[0, 3]] == "left_knee_Z"
    assert human.leg_length == pytest.approx(0.879, abs=1e-3)
    # Flat sole below the ankle, heel behind, toe ahead.
    assert human.foot.ankle_height == pytest.approx(0.0765, abs=1e-3)
    assert human.foot.heel[0] < 0 < human.foot.toe[0]
    assert np.allclose(R_BODY_MODEL @ [0, 1, 0], [0, 0, 1])


@pytest.mark.parametrize(
    ("joint", "frame", "axis", "sign"),
    [
        ("left_hip_Z", "left_foot", 0, +1),  # hip flexion: foot forward (model x)
        ("right_hip_Z", "right_foot", 0, +1),
        ("left_knee_Z", "left_foot", 0, -1),  # knee flexion: foot backward
        ("right_knee_Z", "right_foot", 0, -1),
        ("left_hip_X", "left_foot", 2, -1),  # abduction: left foot to the left (model -z)
        ("right_hip_X", "right_foot", 2, +1),  # abduction: right foot to the right (+z)
        ("middle_lumbar_Z", "middle_head", 0, +1),  # trunk flexion: head forward
        ("left_shoulder_Z", "left_hand", 0, +1),  # shoulder flexion: hand forward
        ("right_shoulder_Z", "right_hand", 0, +1),
        ("left_shoulder_X", "left_hand", 2, -1),  # shoulder abduction: hand outwards
        ("right_shoulder_X", "right_hand", 2, +1),
    ],
)
def test_flexion_signs(human, joint, frame, axis, sign):
    """Each sign the procedural gait assumes, checked on the model (pelvis frame = world)."""
    q0 = human.neutral()
    q1 = q0.copy()
    q1[human.model.idx_qs[human.model.getJointId(joint)]] = 0.3
    d = frame_position(human, q1, frame) - frame_position(human, q0, frame)
    assert sign * d[axis] > 0.02


def test_ankle_flexion_raises_the_toes(human):
    q0 = human.neutral()
    q1 = q0.copy()
    q1[human.model.idx_qs[human.model.getJointId("left_ankle_Z")]] = 0.3
    data = human.model.createData()
    pin.framesForwardKinematics(human.model, data, q1)
    m = data.oMf[human.model.getFrameId("left_foot")]
    toe = m.act(human.foot.toe)
    heel = m.act(human.foot.heel)
    assert toe[1] > heel[1] + 0.05  # model y is up


def test_missing_model(tmp_path):
    with pytest.raises(HumanModelError, match="not found"):
        HumanModel(tmp_path / "nope.urdf")


def test_unreadable_model(tmp_path):
    bad = tmp_path / "human.urdf"
    bad.write_text("<robot name='x'><link name='a'/><joint name='j' type='revolute'>")
    with pytest.raises(HppIrrtError, match="not a valid URDF"):
        HumanModel(bad)


def test_model_without_legs(tmp_path):
    urdf = tmp_path / "stick.urdf"
    urdf.write_text(
        "<robot name='stick'><link name='middle_pelvis'/><link name='b'/>"
        "<joint name='j' type='revolute'><parent link='middle_pelvis'/><child link='b'/>"
        "<axis xyz='0 0 1'/><limit lower='-1' upper='1' effort='1' velocity='1'/></joint></robot>"
    )
    with pytest.raises(HumanModelError, match="no joint 'left_hip_Z'"):
        HumanModel(urdf)
