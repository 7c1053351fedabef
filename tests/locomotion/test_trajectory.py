"""PATH_TO_TRAJ: body-frame limits checked densely, the planned path followed exactly (θ
included), rest at both ends, stops and turns in place at corners, smooth multi-piece paths
walked without stopping, and bad root paths."""

from __future__ import annotations

import numpy as np
import pytest

from hpp_irrt.locomotion import (
    LocomotionLimits,
    RootPathError,
    RootTrajectory,
    path_to_trajectory,
)
from hpp_irrt.locomotion.root_path import (
    BlendOptions,
    RootPathOptions,
    as_root_path,
    root_path_xytheta,
    root_space,
    to_planar,
)
from hpp_irrt.locomotion.root_pieces import chunked
from hpp_irrt.locomotion.trajectory import TrajectoryOptions

from .conftest import check_limits, distance_to_polyline

LIMITS = LocomotionLimits()


def s_curve(n: int = 60, heading_offset: float = 0.0) -> np.ndarray:
    """An S-shaped path; the heading is the tangent plus an offset (side-ways walking)."""
    u = np.linspace(0.0, 1.0, n)
    x, y = 8.0 * u, 1.5 * np.sin(2 * np.pi * u)
    th = np.unwrap(np.arctan2(np.gradient(y), np.gradient(x))) + heading_offset
    return np.column_stack([x, y, th])


@pytest.mark.parametrize("offset", [0.0, 0.5, np.pi])  # forwards, crab-wise, backwards
def test_limits_hold_between_grid_points(offset):
    traj = path_to_trajectory(s_curve(heading_offset=offset), LIMITS)
    check_limits(traj, LIMITS)
    c = traj.controls(np.linspace(0, traj.duration, 400))
    if offset == np.pi:
        assert c[:, 0].min() < -0.4  # backwards at close to the backward limit
    if offset == 0.5:
        assert np.abs(c[:, 2]).max() > 0.25  # lateral speed near its limit


def test_starts_and_ends_at_rest_and_is_time_optimal():
    traj = path_to_trajectory(s_curve(), LIMITS)
    c = traj.controls(np.array([0.0, traj.duration]))
    assert np.allclose(c, 0.0, atol=1e-6)
    # Some limit is active most of the time: the speed reaches the forward limit.
    v = traj.controls(np.linspace(0, traj.duration, 500))[:, 0]
    assert v.max() > 0.95 * LIMITS.forward_speed


def planned_heading_error(traj: RootTrajectory, path, t: np.ndarray) -> np.ndarray:
    """|θ(t) − θ_planned| (rad) at the planned path's parameter the trajectory stands for."""
    return np.abs(plan_gap(traj, path, t)[:, 2])


def plan_gap(traj: RootTrajectory, path, t: np.ndarray) -> np.ndarray:
    """Tangent from the planned configuration to the trajectory's, at each time."""
    planned = chunked(path.eval_many, traj.path_parameter(t))
    return chunked(path.space.differences, planned, traj.configurations(t))


def test_follows_the_path():
    xyt = s_curve()
    path, _ = as_root_path(xyt)
    traj = path_to_trajectory(xyt, LIMITS)
    t = np.linspace(0.0, traj.duration, 2000)
    poses = traj(t)
    assert distance_to_polyline(poses[:, :2], xyt[:, :2]).max() < 0.01
    assert np.allclose(poses[0], xyt[0], atol=1e-9) and np.allclose(poses[-1], xyt[-1], atol=1e-9)
    assert planned_heading_error(traj, path, t).max() < np.radians(1.0)
    # Away from the corner blends, the root is exactly the planned path (through eval_many).
    kinds = {p.kind for p in traj.curve.pieces}
    assert kinds == {"path", "blend"}
    gap = np.linalg.norm(plan_gap(traj, path, t), axis=1)
    assert (gap < 1e-9).any() and gap.max() < 0.01  # blends: a few mm from the plan at most


def test_without_blends_the_trajectory_is_the_path_and_stops_at_corners():
    xyt = np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [2.0, 2.0, 0.8], [4.0, 2.0, 0.8]])
    opts = TrajectoryOptions(path=RootPathOptions(blend=BlendOptions(enabled=False)))
    path, _ = as_root_path(xyt)
    traj = path_to_trajectory(xyt, LIMITS, opts)
    assert len(traj.sections) == 3 and traj.curve.stops == 2 and traj.curve.blends == 0
    t = np.linspace(0.0, traj.duration, 3000)
    assert np.abs(plan_gap(traj, path, t)).max() < 1e-9
    # At rest where the tangent jumps.
    for section in traj.sections[1:]:
        assert np.allclose(traj(np.array([section.start]), 1), 0.0, atol=1e-9)
    check_limits(traj, LIMITS)


def test_heading_of_blends_stays_within_the_bound():
    """Turn on the spot, then walk: the blend may not drift from the planned heading."""
    xyt = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.2], [3.0, 1.0, 1.2], [3.0, 3.0, 0.0]])
    path, _ = as_root_path(xyt)
    traj = path_to_trajectory(xyt, LIMITS)
    assert traj.curve.blends == 2
    t = np.linspace(0.0, traj.duration, 4000)
    bound = BlendOptions().max_heading_deviation
    assert planned_heading_error(traj, path, t).max() <= bound + 1e-9
    check_limits(traj, LIMITS)


class ArcPath:
    """A path of four quarter-circle pieces whose tangent is continuous at the junctions
    (like a Bézier path): heading along the tangent, parameter = metric arc length."""

    def __init__(self, radius: float = 2.0, weight: float = 0.5) -> None:
        self.space = root_space("planar", weight)
        self.radius = radius
        self.speed = np.hypot(1.0, weight / radius)  # metric length per metre of arc
        self.length = self.speed * radius * 2 * np.pi
        self.cumulative = np.linspace(0.0, self.length, 5)
        self.waypoints = self.eval_many(self.cumulative)

    def _angle(self, s):
        return np.asarray(s, dtype=float) / (self.speed * self.radius)

    def eval_many(self, s):
        a = self._angle(np.atleast_1d(s))
        xyt = np.column_stack([self.radius * np.sin(a), self.radius * (1 - np.cos(a)), a])
        neutral = np.repeat(self.space.neutral()[None], len(a), 0)
        return chunked(self.space.integrates, neutral, xyt)

    def eval(self, s):
        return self.eval_many([s])[0]

    def derivative(self, s):
        a = float(self._angle(s))
        k = 1.0 / (self.speed * self.radius)
        return k * np.array([self.radius * np.cos(a), self.radius * np.sin(a), 1.0])


def test_a_smooth_multi_piece_path_is_walked_without_stopping():
    path = ArcPath()
    traj = path_to_trajectory(path, LIMITS)
    assert len(traj.sections) == 1 and traj.curve.blends == 0 and traj.curve.stops == 0
    t = np.linspace(0.0, traj.duration, 3000)[1:-1]
    assert traj.controls(t)[:, 0].min() > 0.0  # never at rest inside
    poses = traj(t)
    assert np.abs(np.hypot(poses[:, 0], poses[:, 1] - path.radius) - path.radius).max() < 1e-9
    assert planned_heading_error(traj, path, t).max() < 1e-9
    check_limits(traj, LIMITS)


def test_body_limits_are_not_world_boxes():
    """Walking along y with the heading along y is forward walking: it reaches the forward
    speed limit, which a world-axis box on ẏ with the lateral limit would forbid."""
    u = np.linspace(0, 1, 20)
    path = np.column_stack([0 * u, 4 * u, np.full_like(u, np.pi / 2)])
    traj = path_to_trajectory(path, LIMITS)
    c = traj.controls(np.linspace(0, traj.duration, 500))
    assert c[:, 0].max() > 1.4 and np.abs(c[:, 2]).max() < 1e-6


def test_accepts_planar_configurations_and_path_objects():
    path = s_curve()

    class FakePath:
        waypoints = to_planar(path)

    a = path_to_trajectory(to_planar(path), LIMITS)
    b = path_to_trajectory(FakePath(), LIMITS)
    c = path_to_trajectory(path, LIMITS)
    assert a.duration == pytest.approx(c.duration, rel=1e-6)
    assert b.duration == pytest.approx(c.duration, rel=1e-6)


def test_planar_heading_is_unwrapped_across_pi():
    """A turn through θ = ±π given as (cos, sin) pairs turns by the short way, continuously."""
    th = np.linspace(3 * np.pi / 4, 5 * np.pi / 4, 20)
    xy = np.column_stack([np.cos(th - np.pi / 2), np.sin(th - np.pi / 2)]) * 2.0
    q = np.column_stack([xy, np.cos(th), np.sin(th)])
    xyt = root_path_xytheta(q)
    assert np.allclose(np.diff(xyt[:, 2]), np.diff(th), atol=1e-9)


def test_translation2d_heading_follows_walking_direction():
    u = np.linspace(0, 1, 30)
    xy = np.column_stack([3 * u, 3 * u])
    xyt = root_path_xytheta(xy, root_joint="translation2d")
    assert np.allclose(xyt[:, 2], np.pi / 4)
    traj = path_to_trajectory(xy, LIMITS, root_joint="translation2d")
    c = traj.controls(np.linspace(0, traj.duration, 200))
    assert np.abs(c[:, 2]).max() < 1e-6 and c[:, 0].max() > 1.4


def test_translation2d_turns_in_place_at_corners():
    xy = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, -2.0]])
    traj = path_to_trajectory(xy, LIMITS, root_joint="translation2d")
    assert [p.kind for p in traj.curve.pieces] == ["path", "turn", "path"]
    walk0, turn, walk1 = traj.sections
    t = np.linspace(turn.start, turn.start + turn.duration, 200)
    poses = traj(t)
    assert np.allclose(poses[:, :2], [2.0, 0.0], atol=1e-12)  # turning on the spot
    assert poses[0, 2] == pytest.approx(0.0, abs=1e-9)
    assert poses[-1, 2] == pytest.approx(-np.pi / 2, abs=1e-9)  # the short way, to the right
    for section in (walk0, walk1):
        ts = np.linspace(section.start, section.start + section.duration, 100)[1:-1]
        c = traj.controls(ts)
        assert np.abs(c[:, 2]).max() < 1e-9 and c[:, 0].min() > 0  # forwards, no side step
    check_limits(traj, LIMITS)


@pytest.mark.parametrize(
    ("path", "root_joint", "match"),
    [
        (np.array([[0.0, 0.0, 0.0]]), None, "at least 2"),
        (np.array([[0.0, 0.0, 0.0], [np.nan, 1.0, 0.0]]), None, "NaN"),
        (np.array([[0.0, 0.0, 1.0, 0.0], [1.0, 0.0, 0.5, 0.0]]), None, "unit circle"),
        (np.zeros((5, 3)), None, "zero length"),
        (np.zeros((4, 7)), None, "free flyer"),
        (np.zeros((4, 7)), "freeflyer", "'freeflyer' root joint"),
        (np.zeros((4, 3)), "planar", "nq 4"),
        (np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 4.0]]), None, "jumps"),
        ("not a path", None, "not an array"),
        (np.arange(5.0), None, "2-D array"),
    ],
)
def test_bad_paths(path, root_joint, match):
    with pytest.raises(RootPathError, match=match):
        path_to_trajectory(path, LIMITS, root_joint=root_joint)


def test_jump_in_a_dense_path():
    u = np.linspace(0, 1, 50)
    path = np.column_stack([2 * u, 0 * u, 0 * u])
    path[25:, 1] += 1.5  # teleport 1.5 m sideways between waypoints 24 and 25
    with pytest.raises(RootPathError, match="jumps between waypoints 24 and 25"):
        path_to_trajectory(path, LIMITS)


def test_sparse_shortcut_path_is_not_a_jump():
    """A shortcut path has long straight segments of very different lengths."""
    path = np.array(
        [[0.6, 5.6, 0.0], [2.0, 5.6, 0.0], [3.0, 4.5, -1.57], [3.0, 2.0, -1.57], [8.2, 1.2, 0.0]]
    )
    traj = path_to_trajectory(path, LIMITS)
    assert traj.duration > 5.0
    check_limits(traj, LIMITS)


def test_a_long_segment_of_a_path_is_not_a_jump():
    """Short steps then a 3 m shortcut: a jump for a bare array, not for a planner's path."""
    xyt = np.vstack(
        [np.column_stack([0.05 * np.arange(30), np.zeros(30), np.zeros(30)]), [[4.45, 0.0, 0.0]]]
    )
    with pytest.raises(RootPathError, match="jumps between waypoints 29 and 30"):
        path_to_trajectory(xyt, LIMITS)
    path, _ = as_root_path(xyt[:2])
    planned = type(path)(path.space, to_planar(xyt))
    traj = path_to_trajectory(planned, LIMITS)
    assert traj(np.array([traj.duration]))[0] == pytest.approx(xyt[-1], abs=1e-9)


def test_timed_samples_validation():
    with pytest.raises(RootPathError, match="increase strictly"):
        RootTrajectory.from_samples(np.array([0.0, 1.0, 1.0]), np.zeros((3, 3)))
    with pytest.raises(RootPathError, match="NaN"):
        RootTrajectory.from_samples(np.array([0.0, 1.0]), np.array([[0, 0, 0], [np.nan, 0, 0]]))
