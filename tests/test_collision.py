import coal
import numpy as np
import pinocchio as pin

from hpp_irrt.collision import CollisionChecker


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
