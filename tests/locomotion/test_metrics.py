"""Walk-quality measures on trajectories whose answers are known, and the clearance of the
human's meshes against an exact distance computation."""

from __future__ import annotations

import dataclasses

import coal
import numpy as np
import pinocchio as pin
import pytest

from hpp_irrt.locomotion import LocomotionLimits, path_to_trajectory
from hpp_irrt.locomotion.metrics import (
    heading_reversals,
    human_clearance,
    human_scene_geometry,
    walk_quality,
)
from hpp_irrt.locomotion.root_path import BlendOptions, RootPathOptions
from hpp_irrt.locomotion.trajectory import TrajectoryOptions

LIMITS = LocomotionLimits()
U = np.linspace(0.0, 1.0, 20)


@pytest.mark.parametrize(
    ("heading", "share"),
    [(0.0, "forward_share"), (np.pi / 2, "sideways_share"), (np.pi, "backward_share")],
)
def test_walking_direction_shares(heading, share):
    path = np.column_stack([2.0 * U, 0 * U, np.full_like(U, heading)])  # along +x
    quality = walk_quality(path_to_trajectory(path, LIMITS))
    assert getattr(quality, share) == pytest.approx(1.0)
    assert quality.distance == pytest.approx(2.0, rel=1e-3)
    assert quality.stops == 0 and quality.heading_reversals == 0


def test_curvature_of_a_circle():
    a = np.linspace(0.0, np.pi, 200)
    path = np.column_stack([2 * np.sin(a), 2 - 2 * np.cos(a), a])  # radius 2 m
    quality = walk_quality(path_to_trajectory(path, LIMITS))
    assert quality.forward_share == pytest.approx(1.0)
    # Straight chords joined by short blends: curvature around 1/2, higher inside blends.
    assert 0.45 < quality.max_curvature < 3.0


def test_stops_and_reversals_of_a_zigzag():
    path = np.array([[0, 0, 0.5], [1, 0.5, 0.5], [2, 0, -0.5], [3, 0.5, 0.5], [4, 0, -0.5]])
    opts = TrajectoryOptions(path=RootPathOptions(blend=BlendOptions(enabled=False)))
    quality = walk_quality(path_to_trajectory(path.astype(float), LIMITS, opts))
    assert quality.stops == 3
    assert quality.heading_reversals == 2  # turn right, then left, then right


def test_heading_reversals_ignore_small_wiggles():
    t = np.linspace(0, 4 * np.pi, 400)
    assert heading_reversals(0.05 * np.sin(t), np.radians(10)) == 0
    assert heading_reversals(0.5 * np.sin(t), np.radians(10)) == 4
    assert heading_reversals(np.linspace(0, 3, 50), np.radians(10)) == 0


def box(name: str, x: float, y: float, size=(0.4, 0.2, 2.0)) -> pin.GeometryObject:
    return pin.GeometryObject(
        name, 0, 0, pin.SE3(np.eye(3), np.array([x, y, 1.0])), coal.Box(*size)
    )


def exact_clearance(anim, obstacles) -> float:
    geom = human_scene_geometry(anim.human, obstacles)
    data, gdata = anim.human.model.createData(), geom.createData()
    out = np.inf
    for q in anim.configurations:
        pin.computeDistances(anim.human.model, data, geom, gdata, q)
        out = min(out, min(r.min_distance for r in gdata.distanceResults))
    return out


def test_human_clearance_matches_exact_distances(walks):
    anim = walks["straight"]  # 6 m along +x, from the origin
    anim = dataclasses.replace(anim, configurations=anim.configurations[::10])
    beside = [box("beside", 3.0, 0.6)]
    result = human_clearance(anim, beside)
    assert result.frames_in_contact == 0 and result.closest_pair[1] == "beside"
    assert result.min_distance == pytest.approx(exact_clearance(anim, beside), abs=1e-3)
    assert 0.05 < result.min_distance < 0.5


def test_human_clearance_counts_frames_in_contact(walks):
    anim = walks["straight"]
    across = [box("across", 6.0, 0.0, size=(0.05, 2.0, 2.0))]  # a thin wall at the end
    result = human_clearance(anim, across)
    assert result.min_distance == 0.0 and result.frames_in_contact > 0
    far = human_clearance(anim, [box("far", 3.0, 5.0)], max_distance=1.0)
    assert far.min_distance == 1.0 and far.frames_in_contact == 0
