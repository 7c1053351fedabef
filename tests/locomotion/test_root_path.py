"""The root curve: corner blends checked against the scene (shrunk, or a stop when they would
collide), and root paths refused with the first colliding waypoint named."""

from __future__ import annotations

import numpy as np
import pytest

from hpp_irrt import CollisionChecker, Path, Problem, load_problem, load_robot, load_scene
from hpp_irrt.locomotion import LocomotionLimits, RootPathError, path_to_trajectory
from hpp_irrt.locomotion.root_path import (
    BlendOptions,
    build_root_curve,
    check_root_path,
    to_planar,
)
from hpp_irrt.resources import robots_dir

# The character box is 0.30 m deep (x) and 0.50 m wide (y). Walking along y = 0 facing +x,
# then side-stepping down x = 2, it passes the inner corner of a block at (1.85, -0.25)
# minus ``gap``: the path is free, a blend cutting the corner is not (it moves the box's
# corner 0.19·r into the block, r the blend radius).
CORNER_PATH = np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [2.0, -2.0, 0.0]])


def block_problem(tmp_path, gap: float) -> Problem:
    x1, y1 = 1.85 - gap, -0.25 - gap
    x0, y0 = x1 - 1.5, y1 - 2.0
    urdf = tmp_path / f"block_{gap}.urdf"
    box = f'<geometry><box size="{x1 - x0} {y1 - y0} 1.0"/></geometry>'
    origin = f'<origin xyz="{0.5 * (x0 + x1)} {0.5 * (y0 + y1)} 0.5"/>'
    urdf.write_text(
        f'<robot name="block"><link name="block"><visual>{origin}{box}</visual>'
        f"<collision>{origin}{box}</collision></link></robot>"
    )
    robot = load_robot(robots_dir() / "character" / "character_box.urdf", "planar")
    start, goal = to_planar(CORNER_PATH[[0, -1]])
    scene = load_scene([urdf])
    # No security margin: the 3 mm gap is narrower than the certified margin at 1 cm.
    return Problem(robot, scene, [-1, -3], [3, 1], start, goal, name="block", security_margin=0)


def colliding_samples(problem: Problem, traj, step: float = 0.005) -> int:
    free = CollisionChecker(problem.space, problem.geometry_model, 0.0)
    t = np.linspace(0.0, traj.duration, int(traj.duration / step * 2) + 2)
    return int(free.collisions(traj.configurations(t)).sum())


def test_a_colliding_blend_falls_back_to_a_stop(tmp_path):
    problem = block_problem(tmp_path, gap=0.003)
    path = Path(problem.space, to_planar(CORNER_PATH))
    check_root_path(path, problem)  # the path itself is free
    traj = path_to_trajectory(path, LocomotionLimits(), problem=problem)
    curve = traj.curve
    assert (curve.blends, curve.refused_blends, curve.stops) == (0, 1, 1)
    assert len(traj.sections) == 2
    assert np.allclose(traj(np.array([traj.sections[1].start]), 1), 0.0, atol=1e-9)
    assert colliding_samples(problem, traj) == 0
    # Without the scene, the blend is made, and it does cut into the block.
    blind = path_to_trajectory(path, LocomotionLimits())
    assert blind.curve.blends == 1 and colliding_samples(problem, blind) > 0


def test_a_blend_shrinks_until_it_is_free(tmp_path):
    problem = block_problem(tmp_path, gap=0.03)
    path = Path(problem.space, to_planar(CORNER_PATH))
    curve = build_root_curve(path, problem=problem)
    blends = [p for p in curve.pieces if p.kind == "blend"]
    assert curve.refused_blends == 0 and len(blends) == 1
    assert 0.0 < blends[0].length < 2 * BlendOptions().radius  # smaller than the first try
    traj = path_to_trajectory(path, LocomotionLimits(), problem=problem)
    assert colliding_samples(problem, traj) == 0


@pytest.fixture(scope="module")
def apartment() -> Problem:
    return load_problem("apartment")


def test_a_colliding_waypoint_is_named(apartment):
    chair = np.array([4.0, 4.0, 1.0, 0.0])
    path = Path(apartment.space, np.array([apartment.q_start, chair, apartment.q_goal]))
    with pytest.raises(RootPathError) as err:
        check_root_path(path, apartment)
    message = str(err.value)
    assert "waypoint 1 (of 3)" in message and "[4.0, 4.0, 1.0, 0.0]" in message
    assert "character_box_0 collides with apartment/dining_chair" in message


def test_a_path_through_furniture_is_refused_between_its_waypoints(apartment):
    path = Path(apartment.space, np.array([apartment.q_start, apartment.q_goal]))
    with pytest.raises(RootPathError, match=r"between waypoints 0 and 1 \(of 2\).*wardrobe"):
        check_root_path(path, apartment)


def test_arrays_are_checked_in_the_problems_space(apartment):
    guide = apartment.guide  # grazes a dining chair and the frame of door D1
    with pytest.raises(RootPathError, match="between waypoints 1 and 2 .*wall"):
        check_root_path(guide, apartment)
    check_root_path(apartment.reference, apartment)  # the proof of solvability is free
    with pytest.raises(RootPathError, match="nq 4, got 2"):
        check_root_path(apartment.reference[:, :2], apartment)


# -- certifying a walked curve that grazes an obstacle --------------------------------------


def _approach(problem, gap: float) -> float:
    """How far the cylinder of apartment_2d moves west from its start until ``gap`` (m)
    of clearance is left to the outer wall (bisection on Coal's distance)."""
    lo, hi = 0.0, 0.4
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        q = problem.q_start - np.array([mid, 0.0])
        inside = problem.checker.collisions(q[None], margin=0.0)[0]
        if not inside and problem.checker.clearance(q).distance > gap:
            lo = mid
        else:
            hi = mid
    return lo


@pytest.mark.parametrize("gap", [3e-4, 2e-5])
def test_a_curve_closer_than_the_check_margin_is_certified_by_refining(gap):
    """A curve that ends ``gap`` from a wall (less than the 1 mm margin of the quick check):
    with the curve to re-sample, the samples near the wall are refined and it is accepted;
    without it they count as collisions. A curve 1 mm into the wall is refused, at its
    first sample that touches."""
    from hpp_irrt.locomotion.root_path import SampledCurve, first_collision

    problem = load_problem("apartment_2d")
    step = 0.002
    length = _approach(problem, gap)

    def configurations(u):
        return problem.q_start[None] - np.outer(u, [1.0, 0.0])

    curve = SampledCurve(configurations, configurations, 0.0)
    u = np.linspace(0.0, length, int(np.ceil(length / step)) + 1)
    assert first_collision(problem, configurations(u), step) is not None  # quick check only
    assert first_collision(problem, configurations(u), step, curve, u) is None

    deeper = np.linspace(0.0, length + gap + 0.001, int(np.ceil(length / step)) + 2)
    bad = first_collision(problem, configurations(deeper), step, curve, deeper)
    assert bad is not None
    touching = problem.checker.collisions(configurations(deeper), margin=0.0)
    first_touch = int(np.flatnonzero(touching)[0])
    assert first_touch - 1 <= bad <= first_touch
