import warnings

import coal
import numpy as np
import pinocchio as pin
import pytest

from hpp_irrt import load_problem
from hpp_irrt.validation.collision import CollisionChecker


def direct_coal(problem, q):
    """Independent oracle: coal.collide on every pair with placements from Pinocchio."""
    model, geom = problem.space.model, problem.geometry_model
    data, gdata = model.createData(), geom.createData()
    pin.updateGeometryPlacements(model, data, geom, gdata, q)
    for pair in geom.collisionPairs:
        a, b = geom.geometryObjects[pair.first], geom.geometryObjects[pair.second]
        request, result = coal.CollisionRequest(), coal.CollisionResult()
        if coal.collide(
            a.geometry, gdata.oMg[pair.first], b.geometry, gdata.oMg[pair.second], request, result
        ):
            return True
    return False


def test_validity_agrees_with_direct_coal_checks(hole):
    checker = CollisionChecker(hole.space, hole.geometry_model, security_margin=0.0)
    Q = hole.space.sample(np.random.default_rng(0), 400)
    batched = checker.collisions(Q)
    single = np.array([checker.in_collision(q) for q in Q])
    oracle = np.array([direct_coal(hole, q) for q in Q])
    np.testing.assert_array_equal(batched, oracle)
    np.testing.assert_array_equal(single, oracle)
    assert 0.05 < oracle.mean() < 0.95  # the sample exercises both outcomes
    assert checker.stats.checks == 800


def test_security_margin_counts_near_misses(hole):
    q = np.array([-0.2, 0.5, 0.5, 0, 0, 0, 1])  # cube face 0.05 m in front of the wall
    tight = CollisionChecker(hole.space, hole.geometry_model, security_margin=0.0)
    wide = CollisionChecker(hole.space, hole.geometry_model, security_margin=0.06)
    assert not tight.in_collision(q)
    assert wide.in_collision(q) and wide.collisions(q[None, :])[0]
    clearance = tight.clearance(q)
    assert 0.0 < clearance.distance < 0.06 + 1e-9


def test_valid_checks_bounds(hole):
    checker = hole.checker
    assert not checker.valid(np.array([[1.5, 0.5, 0.5, 0, 0, 0, 1]]))[0]
    assert checker.valid(hole.q_start[None, :])[0]


def test_verdicts_near_contact_do_not_depend_on_earlier_queries():
    """Pinocchio turns on Coal's cached GJK guess; near contact the verdict then depends
    on the previous query of the pair (and on the thread of a parallel batch), which broke
    exact session replay. Our checkers turn it off."""
    problem = load_problem("silencer")
    margin = 0.5 * problem.resolution * problem.space.point_speed  # the old certified margin
    exact = CollisionChecker(problem.space, problem.geometry_model, 0.0, n_threads=1)
    rng = np.random.default_rng(1)
    Q = problem.space.sample(rng, 1200)
    Q = Q[~exact.collisions(Q)][:100]
    borderline = []  # the robot moved along the contact normal to the margin, ±1e-8 m
    for q in Q:
        c = exact.clearance(q)
        normal = (c.obstacle_point - c.robot_point) / max(c.distance, 1e-12)
        for eps in (-1e-8, 0.0, 1e-8):
            qb = q.copy()
            qb[:3] += (c.distance - margin + eps) * normal
            borderline.append(qb)
    borderline = np.array(borderline)
    others = problem.space.sample(rng, len(borderline))

    def changes(checker: CollisionChecker) -> int:
        first = checker.collisions(borderline)
        n = 0
        for k, q in enumerate(borderline):
            checker.collisions(others[k : k + 1])  # a query elsewhere, then q again
            n += int(checker.collisions(q[None, :])[0] != first[k])
        return n

    for broadphase in (False, True):
        ours = CollisionChecker(
            problem.space, problem.geometry_model, margin, n_threads=1, broadphase=broadphase
        )
        assert changes(ours) == 0
    cached = CollisionChecker(
        problem.space, problem.geometry_model, margin, n_threads=1, broadphase=False
    )
    for request in cached.pool.getGeometryDatas()[0].collisionRequests:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)
            request.enable_cached_gjk_guess = True
    assert changes(cached) > 0, "these configurations are not near enough to contact"


def test_checks_at_another_margin_agree_with_a_checker_of_that_margin(hole):
    """The continuous validation's ladder: one pool per margin, built once, history-free."""
    checker = CollisionChecker(hole.space, hole.geometry_model, 0.0, n_threads=1)
    Q = hole.space.sample(np.random.default_rng(2), 600)
    hits = []
    for margin in (0.0, 0.01, 0.05):
        own = CollisionChecker(hole.space, hole.geometry_model, margin, n_threads=1)
        hits.append(checker.collisions(Q, margin=margin))
        np.testing.assert_array_equal(hits[-1], own.collisions(Q))
    assert hits[0].sum() < hits[1].sum() < hits[2].sum()
    assert checker.pool_for(0.01) is checker.pool_for(0.01)
    assert checker.pool_for() is checker.pool and checker.pool_for(0.0) is checker.pool
    assert checker.stats.checks == 3 * len(Q)
    with pytest.raises(ValueError, match="security margin must be finite and >= 0, got -1"):
        checker.collisions(Q, margin=-1.0)


def test_broad_phase_pools_honour_the_margin():
    problem = load_problem("silencer")
    Q = problem.space.sample(np.random.default_rng(3), 400)
    plain = CollisionChecker(problem.space, problem.geometry_model, 0.0, broadphase=False)
    broad = CollisionChecker(problem.space, problem.geometry_model, 0.0, broadphase=True)
    for margin in (0.0, 0.02, 0.1):
        np.testing.assert_array_equal(
            plain.collisions(Q, margin=margin), broad.collisions(Q, margin=margin)
        )
    # near contact: a margin just above a free configuration's clearance collides, just
    # below it does not, with the broad phase as without
    free = Q[~plain.collisions(Q)][:20]
    clearance = np.array([plain.clearance(q).distance for q in free])
    for factor, expected in ((1.02, True), (0.98, False)):
        for q, d in zip(free, clearance, strict=True):
            assert broad.collisions(q[None], margin=factor * d)[0] == expected


def test_broad_phase_is_chosen_by_the_number_of_pairs(hole):
    silencer = load_problem("silencer")
    assert len(silencer.geometry_model.collisionPairs) >= 100 and silencer.checker.broadphase
    assert len(hole.geometry_model.collisionPairs) < 100 and not hole.checker.broadphase


def test_colliding_pairs_with_and_without_the_margin(hole):
    q = np.array([-0.155, 0.5, 0.5, 0, 0, 0, 1])  # cube face 5 mm in front of the wall
    checker = CollisionChecker(hole.space, hole.geometry_model, security_margin=0.01)
    assert checker.in_collision(q)
    assert len(checker.colliding_pairs(q)) == 1
    assert checker.colliding_pairs(q, margin=0.0) == []
    assert checker.colliding_pairs(q, margin=0.01) == checker.colliding_pairs(q)
