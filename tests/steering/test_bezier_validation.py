"""Certified discretised validation of Bézier edges: never accepts a colliding piece."""

import numpy as np

from hpp_irrt import load_problem
from hpp_irrt.steering import Path
from hpp_irrt.validation.collision import CollisionChecker
from tests.conftest import dense_samples


def test_accepted_prefixes_of_1000_bezier_edges_are_collision_free():
    problem = load_problem("apartment", steering="bezier", distance="forward")
    space = problem.space
    rng = np.random.default_rng(11)
    Q0 = space.sample(rng, 6000)
    Q0 = Q0[problem.checker.valid(Q0)]
    Q1 = space.integrates(Q0, rng.normal(size=(len(Q0), 3)) * [1.5, 1.5, 0.6])
    paths, ok, _ = problem.steering.toward(Q0, Q1)  # curves and turns in place
    paths = paths.take(np.flatnonzero(ok)[:1200])
    assert len(paths) >= 1000
    result = problem.path_validation.validate(paths)
    accepted = np.flatnonzero(result.t > 0)
    assert len(accepted) > 500 and (~result.valid).sum() > 50
    free = CollisionChecker(space, problem.geometry_model, security_margin=0.0)
    pieces = paths.take(accepted).extract(np.zeros(accepted.size), result.t[accepted])
    for k in range(len(pieces)):
        Q = dense_samples(Path(space, local_paths=pieces.take(np.array([k]))), 0.001)
        assert not free.collisions(Q).any(), f"edge {accepted[k]} collides inside its prefix"
