"""Continuous validation: never accepts a colliding edge (margin-free dense re-check 100×
finer), stops within one resolution step of where a dense scan meets an obstacle, costs one
check for an edge blocked at its start and few for a free one, keeps a user's margin."""

from __future__ import annotations

import numpy as np
import pytest

from hpp_irrt import load_problem
from hpp_irrt.steering import StraightPaths
from hpp_irrt.validation import (
    CollisionChecker,
    ContinuousOptions,
    ContinuousPathValidation,
    DiscretizedPathValidation,
)
from tests.conftest import hole_problem

FINER = 100  # the dense re-check: 100 samples per resolution step of robot motion


def random_edges(problem, checker, rng, n, length):
    """``n`` edges of at most ``length`` toward random samples, from random free
    configurations and, about as many, from configurations against the obstacles (ends of
    edges that stopped there, like the nodes a planner adds)."""
    space = problem.space
    free = space.sample(rng, 10 * n)
    free = free[~checker.collisions(free)]
    paths, joined = problem.steering.steer(free[n : 4 * n], space.sample(rng, len(free[n : 4 * n])))
    stopped = problem.path_validation.validate(paths.take(np.flatnonzero(joined)))
    contact = stopped.q[~stopped.valid & (stopped.t > 0)]
    Q0 = rng.permutation(np.concatenate([free[:n], contact[:n]]))
    paths, joined, _ = problem.steering.toward(Q0, space.sample(rng, len(Q0)))
    paths = paths.take(np.flatnonzero(joined)[:n])
    return paths.extract(np.zeros(len(paths)), np.minimum(paths.length, length))


def dense_first_hits(checker, resolution, paths, upto, margin):
    """For each local path, the first parameter in ``[0, upto]`` where a dense scan (a sample
    every ``resolution·κ / FINER`` of robot motion) collides with ``margin``; ``inf`` if none."""
    kappa = checker.space.point_speed
    step = resolution * kappa / (FINER * np.maximum(paths.speed_bound(), 1e-12))
    counts = np.ceil(np.maximum(upto, 0) / step).astype(np.int64) + 1
    edges = np.repeat(np.arange(len(paths)), counts)
    j = np.arange(edges.size) - np.repeat(np.cumsum(counts) - counts, counts)
    t = np.minimum(j * step[edges], upto[edges])
    first = np.full(len(paths), np.inf)
    for lo in range(0, edges.size, 50_000):
        e, s = edges[lo : lo + 50_000], t[lo : lo + 50_000]
        hits = checker.collisions(paths.eval(e, s), margin=margin)
        np.minimum.at(first, e[hits], s[hits])
    return first


CASES = {
    "hole": ("hole", {}, 800),
    "silencer": ("silencer", {}, 300),
    "apartment": ("apartment", {}, 450),
    "apartment-bezier": ("apartment", {"steering": "bezier", "distance": "forward"}, 450),
}


@pytest.mark.parametrize("case", list(CASES))
def test_never_accepts_a_colliding_edge_and_stops_within_a_step_of_contact(case):
    """>= 2000 edges over the four cases (straight and Bézier local paths)."""
    name, options, n = CASES[case]
    problem = load_problem(name, **options)
    validation, res = problem.path_validation, problem.resolution
    assert validation.kind == "continuous" and problem.security_margin == 0.0
    exact = CollisionChecker(problem.space, problem.geometry_model, 0.0)
    length = 2 * problem.extend_step if name == "hole" else min(problem.extend_step, 0.2)
    paths = random_edges(problem, exact, np.random.default_rng(11), n, length)
    assert len(paths) == n
    result = validation.validate(paths)
    np.testing.assert_allclose(result.q[result.valid], paths.Q1[result.valid])
    # sound: the accepted prefix never collides (margin-free, 100x finer)
    collides = dense_first_hits(exact, res, paths, result.t, 0.0)
    assert np.isinf(collides).all(), f"{np.isfinite(collides).sum()} accepted prefixes collide"
    # precise: a stopped edge meets, within one step, a point closer than the tolerance
    stopped = np.flatnonzero(~result.valid)
    assert 0.1 < len(stopped) / len(paths) < 0.9  # both outcomes are exercised
    sub = paths.take(stopped)
    step = paths.length[stopped] / validation.samples(sub)  # one resolution step, in t
    reach = np.minimum(result.t[stopped] + step * (1 + 1 / FINER), sub.length)
    slack = res * problem.space.point_speed / FINER  # robot motion between dense samples
    near = dense_first_hits(exact, res, sub, reach, validation.tolerance + slack)
    assert np.isfinite(near).all(), f"{np.isinf(near).sum()} edges stopped with nothing ahead"
    # most stops are at a real collision of the margin-free dense scan, the others at a graze
    # closer than the tolerance (edges that start against an obstacle and slide along it)
    first = dense_first_hits(exact, res, sub, sub.length, 0.0)
    at_collision = first <= reach
    assert at_collision.mean() > 0.5, f"{at_collision.mean():.0%} of the stops at a collision"
    assert (near[~at_collision] < first[~at_collision]).all()
    # verdicts (the dichotomy of prefix="none"): an accepted path never collides either, and
    # a verdict differs from the prefix search's only on a path that grazes an obstacle
    # closer than the tolerance (both certified, from different cells)
    verdicts = validation.validate(paths, "none")
    whole = np.where(verdicts.valid, paths.length, 0.0)
    collides = dense_first_hits(exact, res, paths, whole, 0.0)
    assert np.isinf(collides).all(), f"{np.isfinite(collides).sum()} accepted paths collide"
    differ = np.flatnonzero(verdicts.valid != result.valid)
    assert differ.size <= 0.01 * len(paths)
    if differ.size:
        sub = paths.take(differ)
        graze = dense_first_hits(exact, res, sub, sub.length, validation.tolerance + slack)
        assert np.isfinite(graze).all()


def test_results_do_not_depend_on_the_other_edges_of_the_batch():
    """Replays rebuild trees exactly: an edge's prefix is the same alone or in a batch."""
    problem = load_problem("silencer")
    exact = CollisionChecker(problem.space, problem.geometry_model, 0.0)
    paths = random_edges(problem, exact, np.random.default_rng(3), 40, 0.1)
    together = problem.path_validation.validate(paths)
    alone = [
        problem.path_validation.validate(paths.take(np.array([k]))).t[0] for k in range(len(paths))
    ]
    np.testing.assert_array_equal(together.t, alone)


def straight(problem, q0, q1):
    return StraightPaths(problem.space, np.atleast_2d(q0), np.atleast_2d(q1))


def test_an_edge_blocked_at_its_start_costs_one_check(hole):
    q0 = hole.q_start.copy()
    q0[:3] = [-0.1502, 0.5, 0.5]  # 0.2 mm in front of the wall (its face at x = -0.05)
    q1 = q0.copy()
    q1[0] += 0.1
    before = hole.checker.stats.checks
    result = hole.path_validation.validate(straight(hole, q0, q1))
    assert hole.checker.stats.checks - before == 1
    assert result.t[0] == 0.0


def test_a_free_edge_costs_fewer_checks_than_discretized(hole):
    """1 m in the open (10 cm from the wall at its closest): the ladder takes big steps."""
    q0, q1 = hole.q_start.copy(), hole.q_start.copy()
    q0[:3], q1[:3] = [-0.4, 0.7, -0.5], [-0.4, -0.3, 0.5]
    paths = straight(hole, q0, q1)
    checks = []
    for validation in (hole.path_validation, DiscretizedPathValidation(hole.checker, 0.01)):
        before = hole.checker.stats.checks
        assert validation.validate(paths).valid[0]
        checks.append(hole.checker.stats.checks - before)
    assert checks[1] == 142  # one per centimetre of 1.41 m
    assert checks[0] <= 25


def test_a_passage_narrower_than_the_old_margin_is_certified(tmp_path):
    """A 2 mm gap on each side of the cube (the hole 0.204 m): the old certified margin
    (7.1 mm) closed it, continuous validation goes through — 0.3 mm from an edge of the hole
    too; 0.1 mm from it, closer than the tolerance (0.22 mm), counts as a contact."""
    problem = hole_problem(tmp_path, hole_size=0.204)
    q0, q1 = problem.q_start.copy(), problem.q_start.copy()
    q0[:3], q1[:3] = [-0.3, 0.0, 0.0], [0.3, 0.0, 0.0]
    assert problem.path_validation.validate(straight(problem, q0, q1)).valid[0]
    old = DiscretizedPathValidation(
        CollisionChecker(problem.space, problem.geometry_model, 0.5 * 0.01 * 2**0.5), 0.01
    )
    assert not old.validate(straight(problem, q0, q1)).valid[0]
    q0[2] = q1[2] = 0.0017
    assert problem.path_validation.validate(straight(problem, q0, q1)).valid[0]
    q0[2] = q1[2] = 0.0019  # 0.1 mm from the top edge of the hole: closer than the tolerance
    result = problem.path_validation.validate(straight(problem, q0, q1))
    assert problem.path_validation.tolerance > 0.0001
    assert not result.valid[0] and 0.1 < result.t[0] < 0.2  # stopped before the wall (x=-0.15)


def test_a_user_margin_is_kept_along_accepted_edges(tmp_path):
    margin = 0.02
    problem = hole_problem(tmp_path, security_margin=margin)
    assert problem.path_validation.kind == "continuous"
    exact = CollisionChecker(problem.space, problem.geometry_model, 0.0)
    paths = random_edges(problem, problem.checker, np.random.default_rng(4), 300, 0.4)
    result = problem.path_validation.validate(paths)
    assert 0.1 < result.valid.mean() < 0.9
    inflated = dense_first_hits(exact, problem.resolution, paths, result.t, margin)
    assert np.isinf(inflated).all()


def test_options_and_description(hole):
    validation = hole.path_validation
    described = validation.describe()
    assert described["kind"] == "continuous" and described["certified"] is True
    assert described["security_margin"] == 0.0
    base = 0.5 * 0.01 * hole.space.point_speed
    assert described["tolerance"] == pytest.approx(base / 32)
    assert described["margins"][0] == pytest.approx(base / 32)
    assert described["margins"][-1] == pytest.approx(base * 16)
    with pytest.raises(ValueError, match="start_level"):
        ContinuousOptions(start_level=9)
    with pytest.raises(ValueError, match="cells_per_round"):
        ContinuousOptions(cells_per_round=0)
    with pytest.raises(ValueError, match="verdicts must be"):
        ContinuousOptions(verdicts="bisect")
    with pytest.raises(ValueError, match="verdict_level"):
        ContinuousOptions(verdict_level=-6)
    assert described["verdicts"] == "dichotomy"
    with pytest.raises(ValueError, match="resolution"):
        ContinuousPathValidation(hole.checker, 0.0)


def test_zero_length_edge_is_valid_at_no_cost(hole):
    before = hole.checker.stats.checks
    result = hole.path_validation.validate(straight(hole, hole.q_start, hole.q_start))
    assert result.valid[0] and hole.checker.stats.checks == before


@pytest.mark.parametrize("name", ["silencer", "apartment"])
def test_what_the_caller_needs_changes_the_cost_not_the_verdict(name):
    """``prefix="found"`` and ``"none"`` give the longest search's verdict on every edge; their
    prefixes are certified (margin-free dense re-check) and no longer; an invalid edge whose
    end collides costs ``"none"`` one check."""
    problem = load_problem(name)
    validation = problem.path_validation
    exact = CollisionChecker(problem.space, problem.geometry_model, 0.0)
    paths = random_edges(problem, exact, np.random.default_rng(5), 300, problem.extend_step)
    results, checks = {}, {}
    for prefix in ("longest", "found", "none"):
        before = problem.checker.stats.checks
        results[prefix] = validation.validate(paths, prefix)
        checks[prefix] = problem.checker.stats.checks - before
    longest = results["longest"]
    assert 0.1 < longest.valid.mean() < 0.9
    for prefix in ("found", "none"):
        result = results[prefix]
        np.testing.assert_array_equal(result.valid, longest.valid)
        assert (result.t <= longest.t + 1e-12).all()
        collides = dense_first_hits(exact, problem.resolution, paths, result.t, 0.0)
        assert np.isinf(collides).all()
    assert checks["none"] < checks["found"] <= checks["longest"]
    end_hits = exact.collisions(paths.Q1) & ~longest.valid
    assert end_hits.any()
    for k in np.flatnonzero(end_hits)[:20]:
        before = problem.checker.stats.checks
        one = validation.validate(paths.take(np.array([k])), "none")
        assert not one.valid[0] and one.t[0] == 0.0
        assert problem.checker.stats.checks - before == 1


def test_an_unknown_prefix_is_refused(hole):
    paths = straight(hole, hole.q_start, hole.q_goal)
    for validation in (hole.path_validation, DiscretizedPathValidation(hole.checker, 0.01)):
        with pytest.raises(ValueError, match="prefix must be one of"):
            validation.validate(paths, "shortest")


def test_discretized_validation_checks_the_end_first_when_only_the_verdict_is_needed(hole):
    """OMPL's order: a path whose end collides costs one check, and ``t = 0``."""
    validation = DiscretizedPathValidation(hole.checker, 0.01)
    q1 = hole.q_start.copy()
    q1[:3] = [0.0, 0.5, 0.5]  # inside the wall
    paths = straight(hole, hole.q_start, q1)
    before = hole.checker.stats.checks
    result = validation.validate(paths, "none")
    assert hole.checker.stats.checks - before == 1
    assert not result.valid[0] and result.t[0] == 0.0
    longest = validation.validate(paths)
    assert not longest.valid[0] and longest.t[0] > 0.0


def test_verdicts_by_dichotomy_cost_fewer_checks_than_the_gallop_and_agree():
    """The dichotomy of ``prefix="none"`` against the prefix search stopped at its first hit
    (``verdicts="gallop"``, the older verdicts), on the same apartment edges."""
    problem = load_problem("apartment")
    exact = CollisionChecker(problem.space, problem.geometry_model, 0.0)
    paths = random_edges(problem, exact, np.random.default_rng(8), 400, problem.extend_step)
    gallop = ContinuousPathValidation(
        problem.checker, problem.resolution, ContinuousOptions(verdicts="gallop")
    )
    checks, valid = {}, {}
    for validation in (problem.path_validation, gallop):
        before = problem.checker.stats.checks
        valid[validation.options.verdicts] = validation.validate(paths, "none").valid
        checks[validation.options.verdicts] = problem.checker.stats.checks - before
    np.testing.assert_array_equal(gallop.validate(paths).valid, valid["gallop"])
    assert 0.1 < valid["dichotomy"].mean() < 0.9
    assert (valid["dichotomy"] != valid["gallop"]).mean() <= 0.01
    assert checks["dichotomy"] < 0.9 * checks["gallop"], checks
