"""PATH_TO_TRAJ then ANIMATE on planned apartment walks: the animation plays the trajectory,
which stays in the free space (margin-free check every centimetre of root motion), keeps the
planned heading within 1° at every frame and respects the gait limits; colliding root paths
and trajectories are refused."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from hpp_irrt import RRT, CollisionChecker, Path, RandomShortcut, RRTConnect, load_problem
from hpp_irrt.locomotion import RootPathError, RootTrajectory, animate, path_to_trajectory
from hpp_irrt.locomotion.animation import Animation
from hpp_irrt.locomotion.root_path import samples_by_displacement, to_planar
from hpp_irrt.locomotion.root_pieces import chunked
from hpp_irrt.locomotion.semi_interactive import walking_problem
from hpp_irrt.optimizers import RandomShortcutOptions

from .conftest import check_limits

SEEDS = range(20)
#: The acceptance check: samples at most 1 cm of robot-point displacement apart.
CHECK_STEP = 0.01


@dataclass
class Walk:
    seed: int
    path: Path
    trajectory: RootTrajectory
    animation: Animation


def plan(problem, seed: int) -> Path:
    """RRT-Connect (straight steering) or RRT (Bézier steering: the semi-interactive
    planner's parts without its user) then a short RandomShortcut."""
    planner = RRT if problem.steering.kind == "bezier" else RRTConnect
    solution = planner(problem, seed=seed).solve(time_limit=120.0)
    assert solution.solved, f"seed {seed}: not solved"
    shortcut = RandomShortcut(problem, RandomShortcutOptions(rounds=30), seed=seed)
    return shortcut.optimize(solution.path)


def walk(problem, controller, seed: int) -> Walk:
    """A planned walk; the tests check its trajectory themselves (``animate`` given the
    problem would check it again, as the refusal tests below show)."""
    path = plan(problem, seed)
    trajectory = path_to_trajectory(path, controller.library.limits, problem=problem)
    animation = animate(trajectory, controller=controller)
    return Walk(seed, path, trajectory, animation)


def single_threaded(problem):
    """One collision thread: verdicts do not depend on it, and on a shared 2-core machine
    two-thread batches made planning ~5x slower."""
    problem.checker.threads = 1
    return problem


@pytest.fixture(scope="module", params=["straight", "walking"])
def apartment(request):
    """The box with straight steering, and with the semi-interactive planner's walking parts
    (Bézier curves whose heading is the tangent, forward-favouring distance)."""
    if request.param == "walking":
        return single_threaded(walking_problem("apartment"))
    return single_threaded(load_problem("apartment"))


@pytest.fixture(scope="module")
def apartment_walks(apartment, controller) -> list[Walk]:
    return [walk(apartment, controller, seed) for seed in SEEDS]


def played_configurations(walk: Walk, radius: float, step: float) -> np.ndarray:
    """Root configurations of the played trajectory at most ``step`` of robot-point motion
    apart, built from its ``(x, y, θ)`` poses (what the viewer shows), not from the curve."""
    traj = walk.trajectory
    times, poses = samples_by_displacement(traj, traj.duration, step, radius)
    q = to_planar(poses)
    assert np.abs(traj.configurations(times) - q).max() < 1e-9  # the same root, both ways
    return q


def test_the_animation_plays_the_trajectory(apartment_walks):
    for w in apartment_walks:
        anim, traj = w.animation, w.trajectory
        moving = anim.times <= traj.duration
        assert np.allclose(anim.root[moving], traj(anim.times[moving]), atol=1e-12), w.seed
        assert np.allclose(anim.root[~moving], traj(np.array([traj.duration])), atol=1e-12)
        assert np.allclose(anim.root[-1], traj(np.array([traj.duration]))[0])


def test_animate_with_the_problem_times_the_path_the_same_way(apartment, controller):
    path = plan(apartment, 0)
    anim = animate(path, controller=controller, problem=apartment)
    traj = path_to_trajectory(path, controller.library.limits, problem=apartment)
    assert anim.motion_duration == pytest.approx(traj.duration, rel=1e-12)
    assert np.allclose(anim.root, traj(anim.times), atol=1e-12)


def test_the_walked_root_is_collision_free(apartment, apartment_walks):
    free = CollisionChecker(apartment.space, apartment.geometry_model, 0.0)
    for w in apartment_walks:
        q = played_configurations(w, apartment.radius, CHECK_STEP)
        hits = free.collisions(q)
        assert not hits.any(), f"seed {w.seed}: {int(hits.sum())} colliding samples"
        frames = to_planar(w.animation.root)
        assert not free.collisions(frames).any(), w.seed


def test_the_animated_heading_is_the_planned_one(apartment_walks):
    for w in apartment_walks:
        anim, traj = w.animation, w.trajectory
        planned = chunked(w.path.eval_many, traj.path_parameter(anim.times))
        shown = to_planar(anim.root)
        error = np.abs(chunked(w.path.space.differences, planned, shown)[:, 2])
        assert np.degrees(error.max()) < 1.0, w.seed


def test_the_walks_respect_the_gait_limits(apartment_walks, library):
    for w in apartment_walks:
        check_limits(w.trajectory, library.limits)


def test_a_colliding_root_path_is_not_animated(apartment, controller):
    chair = np.array([4.0, 4.0, 1.0, 0.0])
    path = Path(apartment.space, np.array([apartment.q_start, chair, apartment.q_goal]))
    with pytest.raises(RootPathError, match=r"waypoint 1 \(of 3\).*dining_chair"):
        animate(path, controller=controller, problem=apartment)
    with pytest.raises(RootPathError, match="waypoint 1"):
        animate(path.waypoints, controller=controller, problem=apartment)


def test_a_colliding_root_trajectory_is_not_animated(apartment, controller):
    times = np.linspace(0.0, 8.0, 9)
    poses = np.column_stack([np.linspace(0.6, 8.2, 9), np.full(9, 5.575), np.zeros(9)])
    traj = RootTrajectory.from_samples(times, poses)  # straight through bedroom 1's wall
    with pytest.raises(RootPathError, match=r"root trajectory at t = .* s.*collides"):
        animate(traj, controller=controller, problem=apartment)


def test_cylinder_walks_face_their_way_and_stay_free(controller):
    """translation2d root: heading along the walking direction, turns in place at corners."""
    problem = single_threaded(load_problem("apartment_2d"))
    free = CollisionChecker(problem.space, problem.geometry_model, 0.0)
    for seed in range(2):
        w = walk(problem, controller, seed)
        traj = w.trajectory
        t, poses = samples_by_displacement(traj, traj.duration, CHECK_STEP, 0.0)
        assert not free.collisions(poses[:, :2]).any(), seed
        planned = chunked(w.path.eval_many, traj.path_parameter(t))
        assert np.abs(planned - poses[:, :2]).max() < 1e-9  # exactly the planned positions
        c = traj.controls(t)
        moving = np.linalg.norm(c[:, [0, 2]], axis=1) > 1e-6
        assert np.abs(c[moving, 2]).max() < 1e-6 and c[moving, 0].min() > 0  # forwards
        assert traj.curve.stops == len([p for p in traj.curve.pieces if p.kind == "turn"])
