"""The benchmark problems of issues 11 and 12: each loads, its start and goal are valid, its
``[reference]`` is collision free margin-free at 1 mm (in the problem's units), and its
``[guide]`` is what its file says (a few waypoints from start to goal, grazing or not)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from hpp_irrt import CollisionChecker, load_problem


@dataclass(frozen=True)
class Expected:
    """What a problem file says about itself (lengths in millimetres)."""

    #: the reference keeps more than discretized validation's certified margin everywhere
    certified: bool
    #: the guide's deepest collision, margin-free (0: the guide is collision free)
    guide_depth: float
    #: its smallest clearance when collision free
    guide_clearance: float = 0.0
    #: most waypoints of the guide: a few per narrow passage
    guide_waypoints: int = 12


EXPECTED = {
    "slot": Expected(certified=True, guide_depth=0.9),
    "crate": Expected(certified=True, guide_depth=5.0),
    "doors": Expected(certified=True, guide_depth=12.1),
    "puzzle_mesh": Expected(certified=True, guide_depth=0.0, guide_clearance=34.9),
    "hole_x100": Expected(certified=True, guide_depth=33.2),
    "silencer_x100": Expected(certified=True, guide_depth=13.2),
    "silencer_hard": Expected(certified=True, guide_depth=2.7),
    "silencer_tight": Expected(certified=True, guide_depth=2.7),
    "silencer_tight6": Expected(certified=True, guide_depth=2.7),
    "silencer_tight7": Expected(certified=True, guide_depth=2.7),
    "silencer_luggage": Expected(certified=True, guide_depth=9.8, guide_waypoints=22),
}


def _mm(verify, name: str) -> float:
    """One millimetre in the units of problem ``name``."""
    return 0.001 / verify.LENGTH_UNITS[name]


def test_every_problem_is_verified_by_the_tool(verify):
    assert set(EXPECTED) <= set(verify.LENGTH_UNITS)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_start_and_goal_are_valid(name, verify):
    problem = load_problem(name)  # refuses a start or goal in collision
    mm = _mm(verify, name)
    for q in (problem.q_start, problem.q_goal):
        assert problem.checker.clearance(q).distance > verify.discretized_margin(problem)
        assert problem.checker.clearance(q).distance > mm


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_reference_is_collision_free_margin_free_at_1_mm(name, verify):
    problem = load_problem(name)
    reference = problem.reference
    assert reference is not None and len(reference) >= 2
    assert problem.space.distance(reference[0], problem.q_start) < 1e-9
    assert problem.space.distance(reference[-1], problem.q_goal) < 1e-9
    mm = _mm(verify, name)
    Q = verify.dense_samples(problem, reference, mm)
    # no robot point moves more than 1 mm, no rotation more than 0.5 degree between samples
    V = problem.space.differences(Q[:-1], Q[1:])
    assert problem.space.weighted_norms(V).max() * problem.space.point_speed <= mm * (1 + 1e-9)
    for block in (b for b in problem.space.blocks if b.rotational):
        angles = np.linalg.norm(V[:, block.iv : block.iv + block.nv], axis=1)
        assert angles.max() <= np.radians(0.5) * (1 + 1e-9)
    free = CollisionChecker(problem.space, problem.geometry_model, security_margin=0.0)
    hits = free.collisions(Q)
    assert not hits.any(), f"{hits.sum()} of {len(Q)} samples collide (first: {np.argmax(hits)})"
    assert problem.space.within_bounds(Q).all()
    if problem.security_margin > 0:  # ... and its own margin (5 mm on silencer_tight)
        kept = problem.checker.collisions(Q)
        assert not kept.any(), f"closer than the problem's margin {problem.security_margin}"
    if EXPECTED[name].certified:
        margin = verify.discretized_margin(problem)
        assert margin > mm  # the margin-free check above is the weaker one
        certified = CollisionChecker(problem.space, problem.geometry_model, security_margin=margin)
        margin_hits = certified.collisions(Q)
        assert not margin_hits.any(), f"closer than the certified margin {margin} somewhere"


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_guide_is_a_sketch_from_start_to_goal(name, verify):
    problem = load_problem(name)
    guide = problem.guide
    assert guide is not None and 2 <= len(guide) <= EXPECTED[name].guide_waypoints
    assert problem.space.distance(guide[0], problem.q_start) < 1e-9
    assert problem.space.distance(guide[-1], problem.q_goal) < 1e-9
    mm = _mm(verify, name)
    check = verify.check_path(problem, guide, mm)
    expected = EXPECTED[name]
    if expected.guide_depth > 0:
        assert check.colliding > 0
        assert check.depth / mm == pytest.approx(expected.guide_depth, abs=0.2)
    else:
        assert check.colliding == 0
        assert check.clearance / mm == pytest.approx(expected.guide_clearance, abs=0.2)


@pytest.mark.parametrize(
    ("copy", "original", "parameters"),
    [
        ("hole_x100", "hole", {"hole_size": 0.30}),
        ("silencer_x100", "silencer", None),
    ],
)
def test_scaled_copy_is_the_original_times_100(copy, original, parameters):
    big, small = load_problem(copy), load_problem(original, parameters)
    space = small.space
    t = space.vector_mask  # translation coordinates (rotations: unchanged)
    np.testing.assert_allclose(big.space.lower[t], 100 * space.lower[t])
    np.testing.assert_allclose(big.space.upper[t], 100 * space.upper[t])
    for a, b in [
        (big.q_start, small.q_start),
        (big.q_goal, small.q_goal),
        (big.guide, small.guide),
        (big.reference, small.reference),
    ]:
        np.testing.assert_allclose(a[..., t], 100 * b[..., t], atol=1e-9)
        np.testing.assert_allclose(a[..., ~t], b[..., ~t], atol=1e-12)
    for attribute in ("resolution", "extend_step", "rotation_weight", "security_margin", "radius"):
        assert getattr(big, attribute) == pytest.approx(100 * getattr(small, attribute))
    assert big.space.point_speed == pytest.approx(space.point_speed)
    # Same collisions on the same configurations, and distances x100.
    rng = np.random.default_rng(0)
    Q = space.sample(rng, 2000)
    Q_big = Q.copy()
    Q_big[:, t] *= 100
    np.testing.assert_array_equal(big.checker.collisions(Q_big), small.checker.collisions(Q))
    free = np.flatnonzero(~small.checker.collisions(Q))[:20]
    for i in free:
        d_big = big.checker.clearance(Q_big[i]).distance
        assert d_big == pytest.approx(100 * small.checker.clearance(Q[i]).distance, rel=1e-4)
