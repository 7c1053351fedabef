"""Decimated keyframes: every original frame reproduced within the bound, fewer keys."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from hpp_irrt.viewer.keyframes import CompactAnimation


def _smooth_motion(frames: int = 200):
    t = np.linspace(0.0, 4.0, frames)
    positions = np.column_stack([np.cos(t), np.sin(2 * t), 0.1 * t])
    rotations = np.array([pin.rpy.rpyToMatrix(0.5 * np.sin(3 * s), 0.2 * np.cos(s), s) for s in t])
    return positions, rotations


def vertex_error(anim, node, positions, rotations, points, player) -> float:
    """Largest displacement, over all frames and all ``points`` of the node's body (in its
    frame), between the original motion and what the player shows."""
    tracks = {t.name: t for t in anim.tracks[node]}

    def shown(name: str, k: int, still: np.ndarray) -> np.ndarray:
        t = tracks.get(name)
        return still if t is None else player("." + name, t.frames, t.values, k)

    worst = 0.0
    for k in range(len(positions)):
        p, R = shown("position", k, positions[0]), shown("quaternion", k, rotations[0])
        true = points @ rotations[k].T + positions[k]
        seen = points @ R.T + p
        worst = max(worst, float(np.max(np.linalg.norm(true - seen, axis=1))))
    return worst


def sphere_points(radius: float, n: int = 200) -> np.ndarray:
    d = np.random.default_rng(0).normal(size=(n, 3))
    return radius * d / np.linalg.norm(d, axis=1, keepdims=True)


@pytest.mark.parametrize(("tolerance", "at_most"), [(1e-2, 0.35), (1e-3, 0.8), (1e-5, 1.0)])
def test_every_frame_is_reproduced_within_the_tolerance_with_fewer_keys(tolerance, at_most, player):
    positions, rotations = _smooth_motion()
    anim = CompactAnimation(fps=30, tolerance=tolerance)
    anim.add_node("/meshcat/body", positions, rotations, radius=0.5)
    error = vertex_error(anim, "/meshcat/body", positions, rotations, sphere_points(0.5), player)
    assert error <= tolerance * (1 + 1e-3)
    assert anim.original_keys == 2 * len(positions)
    assert anim.keys <= at_most * anim.original_keys  # the size reduction


def test_a_tighter_tolerance_keeps_more_keys():
    positions, rotations = _smooth_motion()
    counts = []
    for tolerance in (1e-2, 1e-3, 1e-4):
        anim = CompactAnimation(fps=30, tolerance=tolerance)
        anim.add_node("/meshcat/body", positions, rotations, radius=0.5)
        counts.append(anim.keys)
    assert counts[0] < counts[1] < counts[2] <= 2 * len(positions)


def test_still_nodes_and_still_tracks_are_left_out():
    frames = 60
    still_p, still_R = np.zeros((frames, 3)), np.repeat(np.eye(3)[None], frames, axis=0)
    sliding = np.column_stack([np.linspace(0, 1, frames), np.zeros(frames), np.zeros(frames)])
    anim = CompactAnimation(fps=30, tolerance=1e-3)
    anim.add_node("/meshcat/still", still_p, still_R, radius=1.0)
    anim.add_node("/meshcat/sliding", sliding, still_R, radius=1.0)
    paths = [clip["path"] for clip in anim.lower()]
    assert paths == ["/meshcat/sliding"]  # the still node is not animated at all
    (track,) = anim.tracks["/meshcat/sliding"]  # and the slider has no rotation track
    assert track.name == "position"
    np.testing.assert_array_equal(track.frames, [0, frames - 1])  # a line: its two ends


def test_payload_is_three_js_flat_typed_arrays():
    positions, rotations = _smooth_motion(50)
    anim = CompactAnimation(fps=25, tolerance=1e-3)
    anim.add_node("/meshcat/body", positions, rotations, radius=0.5)
    (clip,) = anim.lower()
    assert clip["clip"]["fps"] == 25
    for lowered, track in zip(clip["clip"]["tracks"], anim.tracks["/meshcat/body"], strict=True):
        assert lowered["name"] == "." + track.name
        times = np.frombuffer(lowered["times"].data, dtype=np.float32)
        values = np.frombuffer(lowered["values"].data, dtype=np.float32)
        np.testing.assert_array_equal(times, track.frames)
        np.testing.assert_allclose(values.reshape(track.values.shape), track.values, atol=1e-6)


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="frame rate"):
        CompactAnimation(fps=0, tolerance=1e-3)
    with pytest.raises(ValueError, match="tolerance"):
        CompactAnimation(fps=30, tolerance=-1)
    anim = CompactAnimation(fps=30, tolerance=1e-3)
    positions, rotations = _smooth_motion(20)
    anim.add_node("/meshcat/a", positions, rotations, radius=0.1)
    with pytest.raises(ValueError, match="10 frames, the animation has 20"):
        anim.add_node("/meshcat/b", positions[:10], rotations[:10], radius=0.1)
    with pytest.raises(ValueError, match=">= 2 frames"):
        anim.add_node("/meshcat/c", positions[:1], rotations[:1], radius=0.1)
