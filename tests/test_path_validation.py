import numpy as np
import pytest

from hpp_irrt.steering import StraightPaths
from hpp_irrt.validation.collision import CollisionChecker
from hpp_irrt.validation.discretized import DiscretizedPathValidation, certified_margin
from tests.conftest import assert_path_collision_free, hole_problem


@pytest.fixture
def hole_discretized(tmp_path):
    return hole_problem(tmp_path, validation="discretized")


def straight(problem, Q0, Q1):
    return StraightPaths(problem.space, np.atleast_2d(Q0), np.atleast_2d(Q1))


@pytest.mark.parametrize(("chunk", "first_chunk"), [(7, 7), (7, 1), (32, 3)])
def test_longest_valid_prefix_matches_dense_scan(hole, chunk, first_chunk):
    checker = CollisionChecker(hole.space, hole.geometry_model, security_margin=0.0)
    validation = DiscretizedPathValidation(
        checker, resolution=0.01, chunk=chunk, first_chunk=first_chunk
    )
    rng = np.random.default_rng(5)
    Q0 = hole.space.sample(rng, 300)
    Q0 = Q0[~checker.collisions(Q0)][:60]
    Q1 = hole.space.sample(rng, len(Q0))
    result = validation.validate(straight(hole, Q0, Q1))
    for k in range(len(Q0)):
        n = int(np.ceil(result.length[k] / 0.01))
        t = np.arange(1, n + 1) / n
        hits = checker.collisions(
            hole.space.interpolates(
                np.repeat(Q0[k : k + 1], n, 0), np.repeat(Q1[k : k + 1], n, 0), t
            )
        )
        first = int(np.argmax(hits)) if hits.any() else n
        assert result.t[k] == pytest.approx(first / n * result.length[k])
        assert (
            hole.space.distance(result.q[k], hole.space.interpolate(Q0[k], Q1[k], first / n)) < 1e-9
        )
    assert 0 < result.valid.sum() < len(Q0)


def test_an_edge_blocked_at_its_first_sample_costs_one_check(hole):
    checker = CollisionChecker(hole.space, hole.geometry_model, security_margin=0.0)
    growing = DiscretizedPathValidation(checker, resolution=0.01, chunk=32)
    whole = DiscretizedPathValidation(checker, resolution=0.01, chunk=32, first_chunk=32)
    # from just before the wall (x = -0.05 is its face, the cube's half size 0.1) into it
    q0 = hole.q_start.copy()
    q0[:3] = [-0.156, 0.5, 0.5]
    q1 = q0.copy()
    q1[0] += 0.1
    counts = []
    for validation in (growing, whole):
        before = checker.stats.checks
        result = validation.validate(straight(hole, q0, q1))
        counts.append(checker.stats.checks - before)
        assert result.t[0] == 0.0
    assert counts == [1, 10]
    with pytest.raises(ValueError, match="first_chunk"):
        DiscretizedPathValidation(checker, 0.01, chunk=4, first_chunk=8)


def test_zero_length_edge_is_valid(hole):
    result = hole.path_validation.validate(straight(hole, hole.q_start, hole.q_start))
    assert result.valid[0] and result.length[0] == 0


def test_certified_margin_formula():
    assert certified_margin(0.01, 2**0.5) == pytest.approx(0.005 * 2**0.5)
    assert certified_margin(0.02, 1.0) == pytest.approx(0.01)


def test_point_speed_of_a_rigid_free_flyer_is_the_radius_formula(hole_discretized):
    """κ = √(1 + r²/w²) for a rigid body: the robot's radius is its lever arm."""
    hole = hole_discretized
    kappa = (1 + (hole.radius / hole.rotation_weight) ** 2) ** 0.5
    assert hole.space.point_speed == pytest.approx(kappa, rel=1e-9)
    assert hole.security_margin == pytest.approx(certified_margin(hole.resolution, kappa))
    assert hole.path_validation.kind == "discretized" and hole.path_validation.certified


def test_discretized_validation_without_a_margin_is_not_certified(tmp_path):
    hole = hole_problem(tmp_path, validation="discretized", security_margin=0.0)
    assert hole.security_margin == 0.0
    assert not hole.path_validation.certified
    assert hole.path_validation.describe() == {
        "kind": "discretized",
        "resolution": 0.01,
        "security_margin": 0.0,
        "certified": False,
    }


def test_certified_edges_are_collision_free_between_samples(hole_discretized):
    """Edges accepted with the certified margin never collide when re-checked 10x finer."""
    hole = hole_discretized
    rng = np.random.default_rng(6)
    Q0 = hole.space.sample(rng, 400)
    Q0 = Q0[hole.checker.valid(Q0)][:150]
    Q1 = hole.space.sample(rng, len(Q0))
    result = hole.path_validation.validate(straight(hole, Q0, Q1))
    accepted = np.flatnonzero(result.t > 0)
    assert len(accepted) > 50
    for k in accepted:
        assert_path_collision_free(hole, np.array([Q0[k], result.q[k]]), ends=False)
