"""Shared fixtures: small problems built in code (independent of the shipped files) and
a dense, margin-free re-checker of returned paths."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hpp_irrt import Problem, load_robot, load_scene
from hpp_irrt.resources import robots_dir
from hpp_irrt.scene_generators import generate
from hpp_irrt.validation.collision import CollisionChecker

FINER = 10  # re-check paths at a resolution this many times finer than the planner's


def hole_problem(tmp_path: Path, hole_size: float = 0.34, **kwargs) -> Problem:
    wall = tmp_path / f"wall_{hole_size}.urdf"
    wall.write_text(generate("wall_with_hole", hole_size=hole_size))
    robot = load_robot(robots_dir() / "cube" / "cube.urdf", "freeflyer")
    return Problem(
        robot,
        load_scene([wall]),
        [-1, -1, -1],
        [1, 1, 1],
        [-0.7, 0.5, 0.5, 0, 0, 0, 1],
        [0.7, -0.5, -0.5, 0, 0, 0, 1],
        name="hole",
        **kwargs,
    )


@pytest.fixture
def hole(tmp_path: Path) -> Problem:
    return hole_problem(tmp_path)


def dense_samples(path, step: float) -> np.ndarray:
    """Configurations along ``path`` such that no robot point moves more than ``step``
    between two of them (each local path sampled by its own point-speed bound)."""
    local = path.local_paths
    if local is None:
        return path.waypoints
    n = np.maximum(1, np.ceil(local.length * local.speed_bound() / step)).astype(np.int64)
    edge = np.repeat(np.arange(len(n)), n + 1)
    j = np.concatenate([np.arange(k + 1) for k in n])
    return local.eval(edge, j / n[edge] * local.length[edge])


def assert_path_collision_free(
    problem: Problem, waypoints, finer: int = FINER, ends: bool = True
) -> None:
    """Re-check a path (a :class:`~hpp_irrt.steering.Path`, or waypoints joined by straight
    local paths) with no security margin, robot points moving at most ``resolution / finer``
    between samples (and check that it joins the problem's start and goal when ``ends``)."""
    from hpp_irrt.steering.path import Path as CPath

    path = waypoints if isinstance(waypoints, CPath) else CPath(problem.space, waypoints)
    Q = dense_samples(path, problem.resolution / finer)
    checker = CollisionChecker(problem.space, problem.geometry_model, security_margin=0.0)
    hits = checker.collisions(Q)
    assert not hits.any(), f"{hits.sum()} of {len(Q)} re-checked configurations collide"
    assert problem.space.within_bounds(Q).all()
    if not ends:
        return
    np.testing.assert_allclose(Q[0], problem.q_start, atol=1e-9)
    if problem.q_goal is not None:
        assert problem.space.distance(Q[-1], problem.q_goal) < 1e-9
