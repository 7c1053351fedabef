"""The gait sample library: samples, Boulic timing, turning/side-step character, cache."""

from __future__ import annotations

import logging

import numpy as np
import pytest

from hpp_irrt.locomotion import (
    ControlGrid,
    GaitLibrary,
    GaitLibraryError,
    ProceduralGait,
    ProceduralGaitSource,
    load_or_build,
)
from hpp_irrt.locomotion.gait_library import build_procedural_sample
from hpp_irrt.locomotion.ik import LegIK

SMALL = ProceduralGaitSource(
    grid=ControlGrid(forward=(0.0, 1.0), turning=(-0.5, 0.5), lateral=(0.0,)), phase_points=32
)


def test_library_contents(library, human):
    assert len(library.samples) == 90
    assert library.joints.shape == (90, 64, 36)
    lo, hi = human.joint_lower, human.joint_upper
    assert np.all(library.joints >= lo - 1e-9) and np.all(library.joints <= hi + 1e-9)
    # Feet fixed on the floor in every generated cycle.
    assert library.max_slip.max() < 1e-3
    # Every sample has both feet on the floor in double support, never both in the air.
    assert np.all(library.contacts.any(axis=2))
    assert np.all(library.contacts.all(axis=2).any(axis=1))


def test_standing_is_a_sample(library, human):
    s = library.sample_at([0.0, 0.0, 0.0])
    assert np.allclose(s.joints, s.joints[0], atol=1e-6)  # no motion over the cycle
    assert np.allclose(s.displacement, 0.0)
    legs = s.joints[0][human.leg_actuated]
    assert np.allclose(legs[0], legs[1], atol=1e-6)  # symmetric stance


def test_boulic_timing(library):
    """Boulic 1990 for Ht = 0.879 m at 1.5 m/s: RV = 1.706, cycle length 1.346·√RV·Ht =
    1.546 m, duration Dc = 1.346/√RV = 1.031 s, support 0.752·Dc − 0.143."""
    s = library.sample_at([1.5, 0.0, 0.0])
    assert s.displacement[0] == pytest.approx(1.546, abs=0.01)
    assert s.period == pytest.approx(1.031, abs=0.01)
    assert s.duty == pytest.approx(0.752 - 0.143 / s.period, abs=1e-9)


def test_preferred_speed_cadence(human):
    """NOTES.md: at 1.3 m/s, stride ≈ 1.44 m and cadence ≈ 108 steps/min."""
    c = ProceduralGait(human).cycle(np.array([1.3, 0.0, 0.0]))
    assert 1.3 * c.period == pytest.approx(1.44, abs=0.02)
    assert 120.0 / c.period == pytest.approx(108.0, abs=2.0)


def test_turning_sample_turns(library, human):
    """A turning sample is not a straight walk rotated: the body turns by ω·T per cycle,
    pelvis, thorax and head lead the turn, the body leans into it."""
    straight = library.sample_at([1.0, 0.0, 0.0])
    left = library.sample_at([1.0, 1.0, 0.0])
    assert left.displacement[2] == pytest.approx(1.0 * left.period, rel=1e-6)
    assert straight.displacement[2] == pytest.approx(0.0, abs=1e-9)
    # Yaw anticipation (pelvis rz, thorax and head twist) and a lean to the left (roll < 0).
    assert left.pelvis[:, 5].mean() > straight.pelvis[:, 5].mean() + 0.05
    assert left.pelvis[:, 3].mean() < straight.pelvis[:, 3].mean() - 0.05
    j = human.actuated_index

    def head_yaw(s):  # heading of the head relative to the body: pelvis + thorax + neck
        return (
            s.pelvis[:, 5]
            + s.joints[:, j("middle_thoracic_Y")]
            + s.joints[:, j("middle_cervical_Y")]
        )

    assert left.joints[:, j("middle_thoracic_Y")].mean() > 0.05
    assert head_yaw(left).mean() > head_yaw(straight).mean() + 0.2
    # Curved root: lateral displacement per cycle towards the turn.
    assert left.displacement[1] > 0.2


def test_side_step_sample(library, human):
    """Side steps move laterally with the hips abducting alternately, without forward motion
    and without arm swing."""
    side = library.sample_at([0.0, 0.0, 0.3])
    assert side.displacement[1] == pytest.approx(0.3 * side.period, rel=1e-6)
    assert abs(side.displacement[0]) < 1e-9
    hip_x = side.joints[:, human.leg_actuated[:, 1]]  # (K, 2) left, right abduction
    assert np.ptp(hip_x[:, 0]) > 0.1 and np.ptp(hip_x[:, 1]) > 0.1
    arm = side.joints[:, human.actuated_index("left_shoulder_Z")]
    assert np.ptp(arm) < 1e-6
    # Wider stance than forward walking.
    assert side.foot_offset[0, 1] - side.foot_offset[1, 1] > 0.2


def test_sample_cycle_is_periodic(library, human):
    s = library.sample_at([1.0, 0.5, 0.0])
    # The step from the last phase point to the first (next cycle) is as small as the others.
    steps = np.abs(np.diff(np.vstack([s.joints, s.joints[:1]]), axis=0)).max(axis=1)
    assert steps[-1] < 2.0 * np.median(steps) + 0.02


def test_library_roundtrip(tmp_path, human):
    lib = GaitLibrary.build(SMALL, human)
    lib.save(tmp_path / "lib.npz")
    back = GaitLibrary.load(tmp_path / "lib.npz")
    assert np.array_equal(back.controls, lib.controls)
    assert np.array_equal(back.joints, lib.joints)
    assert back.limits == lib.limits


def test_cache_is_reused(library, library_file, human):
    assert library_file.exists()
    again = load_or_build(human=human, cache=library_file)
    assert again.fingerprint == library.fingerprint
    assert np.array_equal(again.joints, library.joints)


def test_corrupt_cache_is_rebuilt(tmp_path, human, caplog):
    path = tmp_path / "lib.npz"
    path.write_bytes(b"this is not a zip file")
    with caplog.at_level(logging.WARNING):
        lib = load_or_build(SMALL, human=human, cache=path)
    assert "corrupt" in caplog.text and "rebuilding" in caplog.text
    assert len(lib.samples) == 4
    assert GaitLibrary.load(path).fingerprint == lib.fingerprint  # rewritten, readable


def test_stale_cache_is_rebuilt(tmp_path, human, caplog):
    path = tmp_path / "lib.npz"
    load_or_build(SMALL, human=human, cache=path)
    other = ProceduralGaitSource(grid=SMALL.grid, phase_points=16)
    with caplog.at_level(logging.WARNING):
        lib = load_or_build(other, human=human, cache=path)
    assert "other parameters" in caplog.text
    assert lib.phase_points == 16


def test_truncated_library_file(tmp_path, human):
    lib = GaitLibrary.build(SMALL, human)
    lib.save(tmp_path / "lib.npz")
    data = (tmp_path / "lib.npz").read_bytes()
    (tmp_path / "cut.npz").write_bytes(data[: len(data) // 2])
    with pytest.raises(GaitLibraryError, match="cannot read"):
        GaitLibrary.load(tmp_path / "cut.npz")


def test_bad_libraries(human):
    with pytest.raises(GaitLibraryError, match="at least one"):
        GaitLibrary([])
    gait, ik = ProceduralGait(human), LegIK(human)
    a = build_procedural_sample(human, gait, ik, np.array([0.5, 0.0, 0.0]), phase_points=16)
    b = build_procedural_sample(human, gait, ik, np.array([0.5, 0.0, 0.0]), phase_points=32)
    with pytest.raises(GaitLibraryError, match="phase resolutions"):
        GaitLibrary([a, b])
