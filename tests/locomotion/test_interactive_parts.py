"""The parts of the interactive locomotion planner: PATH_TO_TRAJ from a start speed, the
incremental animation, the root timeline's joins, the position problem and where targets
land, the taut way, the Bézier optimiser and the simulated target user."""

from __future__ import annotations

import numpy as np
import pytest

from hpp_irrt.devices.errors import DeviceError
from hpp_irrt.devices.target_user import TargetUser, TourOptions
from hpp_irrt.locomotion import LocomotionLimits, TrajectoryError, path_to_trajectory
from hpp_irrt.locomotion.bezier_optimizer import BezierOptimizer
from hpp_irrt.locomotion.continuation import IncrementalAnimator
from hpp_irrt.locomotion.position_space import TargetResolver, position_problem
from hpp_irrt.locomotion.root_path import from_planar
from hpp_irrt.locomotion.semi_interactive import walking_problem
from hpp_irrt.locomotion.timeline import RootTimeline
from hpp_irrt.locomotion.way import Way
from hpp_irrt.steering.path import Path

START = np.array([0.6, 5.575, 1.0, 0.0])


@pytest.fixture(scope="module")
def apartment():
    return walking_problem("apartment")


@pytest.fixture(scope="module")
def position(apartment):
    return position_problem(apartment)


def _bezier(problem, q0, q1) -> Path:
    return Path(problem.space, local_paths=problem.steering.join(q0, q1))


def test_path_to_trajectory_starts_at_the_given_speed(apartment):
    path = _bezier(apartment, START, np.array([2.6, 5.8, np.cos(0.3), np.sin(0.3)]))
    rest = path_to_trajectory(path, problem=apartment)
    moving = path_to_trajectory(path, problem=apartment, start_speed=1.0)
    assert rest.controls(np.array([0.0]))[0, 0] == pytest.approx(0.0, abs=1e-9)
    assert moving.controls(np.array([0.0]))[0, 0] == pytest.approx(1.0, rel=1e-6)
    assert moving.duration < rest.duration
    np.testing.assert_allclose(
        moving(np.array([moving.duration]))[0], rest(np.array([rest.duration]))[0]
    )
    with pytest.raises(TrajectoryError, match="cannot start at 1.700 m/s"):
        path_to_trajectory(path, LocomotionLimits(), problem=apartment, start_speed=1.7)
    with pytest.raises(TrajectoryError, match="start_speed"):
        path_to_trajectory(path, problem=apartment, start_speed=float("nan"))


def test_the_incremental_animation_is_the_one_shot_animation(apartment, controller):
    """Frames made a block at a time equal the frames made at once, on the same motion."""
    timeline = RootTimeline(from_planar(START[None])[0])
    path = _bezier(apartment, START, np.array([2.6, 5.8, np.cos(0.3), np.sin(0.3)]))
    timeline.add(0.4, path_to_trajectory(path, problem=apartment), path)
    join = timeline.join_state(1.5)
    assert join.speed > 0.1  # joined while walking
    path2 = _bezier(apartment, join.q, np.array([3.1, 6.5, np.cos(1.0), np.sin(1.0)]))
    second = path_to_trajectory(path2, problem=apartment, start_speed=join.speed)
    timeline.add(join.t, second, path2)
    # continuity at the join: same pose, same velocity
    before, after = timeline.sample(np.array([join.t - 1e-6, join.t + 1e-6]))[:2]
    np.testing.assert_allclose(before[0], before[1], atol=1e-5)
    np.testing.assert_allclose(after[0][[0, 2]], after[1][[0, 2]], atol=1e-3)
    blocks = IncrementalAnimator(controller)
    parts = [blocks.advance(timeline, 6) for _ in range(30)]
    whole = IncrementalAnimator(controller).advance(timeline, 180)
    Q = np.vstack([p.configurations for p in parts])
    np.testing.assert_allclose(Q, whole.configurations, atol=1e-8)
    np.testing.assert_array_equal(np.vstack([p.contacts for p in parts]), whole.contacts)
    assert parts[-1].contacts.all() and not parts[-1].controls.any()  # standing at the end


def test_join_state_skips_a_turn_in_place(apartment):
    space = apartment.space
    steering = apartment.steering
    turn = steering.turns(START[None], np.array([[0.0, 1.0]]))
    line, _ = steering.steer(np.array([[0.6, 5.575, 0.0, 1.0]]), np.array([[0.6, 6.0, 0.0, 1.0]]))
    path = Path(space, local_paths=type(turn).concatenate([turn, line]))
    timeline = RootTimeline(from_planar(START[None])[0])
    trajectory = path_to_trajectory(path, problem=apartment)
    timeline.add(0.0, trajectory, path)
    state = timeline.state(0.5)
    assert abs(state.controls[1]) > 0.1 and abs(state.controls[0]) < 1e-6  # turning
    join = timeline.join_state(0.5)
    assert join.t > 0.5 and (join.at_rest or join.speed >= 0.05)
    assert abs(join.controls[2]) <= 1e-3 * max(join.speed, 1e-9) or join.at_rest


def test_the_position_cylinder_encloses_the_box(apartment, position):
    """A position free for the cylinder is free for the box at every heading."""
    rng = np.random.default_rng(0)
    xy = rng.uniform([0.3, 0.3], [9.7, 7.7], size=(3000, 2))
    free = xy[position.checker.valid(xy)]
    theta = rng.uniform(-np.pi, np.pi, size=len(free))
    boxes = np.column_stack([free, np.cos(theta), np.sin(theta)])
    assert not apartment.checker.collisions(boxes).any()
    assert position.root_joint == "translation2d" and position.q_goal is None


def test_targets_in_obstacles_go_to_the_nearest_free_position(position):
    resolver = TargetResolver(position)
    for target in ([4.8, 4.0], [3.5, 6.0], [0.1, 0.1], [12.0, 4.0]):
        resolved = resolver.resolve(np.array(target))
        assert resolved.status in ("in collision", "out of bounds")
        assert position.checker.is_valid(resolved.goal)
        clamped = resolved.target
        u = np.arange(-1.5, 1.5, 0.02)
        grid = clamped + np.stack(np.meshgrid(u, u), -1).reshape(-1, 2)
        grid = grid[position.space.within_bounds(grid)]
        best = np.min(np.linalg.norm(grid[position.checker.valid(grid)] - clamped, axis=1))
        assert resolved.moved <= best + 0.03, (target, resolved.moved, best)
    free = resolver.resolve(np.array([2.0, 5.6]))
    assert free.status == "free" and np.array_equal(free.goal, [2.0, 5.6])
    assert resolver.resolve(np.array([2.0, 5.6])) is free  # the same target: kept


def test_the_way_is_taut_and_repaired(position):
    way = Way(position)
    zigzag = np.array([[0.6, 5.575], [1.2, 5.4], [1.8, 5.7], [2.4, 5.45], [2.85, 5.6]])
    taut = way.set(zigzag)
    assert len(taut) == 2  # the corridor is straight: one segment
    repaired = way.repair(np.array([0.9, 5.58]), np.array([2.85, 5.8]))
    assert repaired is not None and np.allclose(repaired[0], [0.9, 5.58])
    assert np.allclose(repaired[-1], [2.85, 5.8])
    assert way.repair(np.array([0.9, 5.58]), np.array([6.0, 2.0])) is None  # too far


def test_the_bezier_optimizer(apartment, position):
    optimizer = BezierOptimizer(apartment, position)
    polyline = np.array([[0.6, 5.575], [2.85, 5.6], [2.85, 6.6], [4.1, 6.6]])
    result = optimizer.optimize(START, polyline, moving=True)
    path = result.path
    np.testing.assert_allclose(path.waypoints[0], START)
    assert path.kind == "bezier" and result.curves >= 1
    dense = path.sample(0.005)
    assert not apartment.checker.collisions(dense).any()
    # a way behind a walking character cannot start along its heading
    behind = np.array([[0.6, 5.575], [0.3, 5.575]])
    assert optimizer.optimize(np.array([0.6, 5.575, 1.0, 0.0]), behind, moving=True) is None
    # at rest, it turns in place first
    rest = optimizer.optimize(
        np.array([1.5, 5.575, 1.0, 0.0]), np.array([[1.5, 5.575], [0.7, 5.575]]), moving=False
    )
    assert rest is not None and rest.turns >= 1


def test_the_target_user(position):
    user = TargetUser(position.space, [[1.0, 5.6], [3.0, 5.6]], [1.0, 2.0], speed=1.0, seed=3)
    assert user.duration == pytest.approx(3.0)
    np.testing.assert_allclose(user.nominal(0.5), [1.0, 5.6])
    np.testing.assert_allclose(user.nominal(2.0), [2.0, 5.6])  # mid-way, minimum jerk
    np.testing.assert_allclose(user.nominal(10.0), [3.0, 5.6])
    assert user.read(1.0) is not None and user.read(1.0) is None  # time must advance
    tour = TargetUser.tour(position, seed=0, options=TourOptions(stops=12, obstacle_share=0.5))
    again = TargetUser.tour(position, seed=0, options=TourOptions(stops=12, obstacle_share=0.5))
    np.testing.assert_array_equal(tour.stops, again.stops)
    hits = position.checker.collisions(tour.stops[1:])
    assert 0 < hits.sum() < len(hits)  # some stops inside obstacles, not all
    assert (np.linalg.norm(np.diff(tour.stops, axis=0), axis=1) >= 2.5).all()
    with pytest.raises(DeviceError, match="holds"):
        TargetUser(position.space, [[1.0, 5.6]], [-1.0])
    with pytest.raises(DeviceError, match="NaN"):
        TargetUser(position.space, [[np.nan, 5.6]])
