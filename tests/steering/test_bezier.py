"""Bézier local paths of the character's root: exact ends, headings, curvature, pieces."""

import numpy as np
import pytest

from hpp_irrt import ProblemError, load_problem
from hpp_irrt.steering import BezierOptions, BezierSteering, SteeringError


@pytest.fixture(scope="module")
def apartment():
    return load_problem("apartment", steering="bezier", distance="forward")


def joined_pairs(problem, n=400, seed=0):
    """Random oriented pairs 0.3–3 m apart, and the Bézier paths joining those it can."""
    rng = np.random.default_rng(seed)
    space = problem.space
    Q0 = space.sample(rng, n)
    step = rng.normal(size=(n, 3)) * [1.0, 1.0, 0.4]
    Q1 = space.integrates(Q0, step)
    paths, ok = problem.steering.steer(Q0, Q1)
    assert 0.05 < ok.mean() < 1.0  # some pairs beyond the curvature bound are refused
    return Q0[ok], Q1[ok], paths.take(ok)


def test_end_points_and_end_tangents_are_exact(apartment):
    Q0, Q1, paths = joined_pairs(apartment)
    k = np.arange(len(paths))
    space = apartment.space
    start, end = paths.eval(k, np.zeros(len(k))), paths.eval(k, paths.length)
    assert max(space.metric.rows(start, Q0).max(), space.metric.rows(end, Q1).max()) < 1e-9
    # the tangent at each end points along the heading (forward) or against it (backward)
    for t, Q in ((np.zeros(len(k)), Q0), (paths.length, Q1)):
        v = paths.derivative(k, t)[:, :2]
        v /= np.linalg.norm(v, axis=1, keepdims=True)
        along = np.einsum("ij,ij->i", v, Q[:, 2:4]) * np.where(paths.direction > 0, 1, -1)
        np.testing.assert_allclose(along[paths.direction != 0], 1.0, atol=1e-9)


def test_heading_is_the_tangent_and_curvature_stays_bounded_when_sampled_densely(apartment):
    _, _, paths = joined_pairs(apartment, seed=1)
    curves = np.flatnonzero(paths.direction != 0)
    u = np.linspace(0.0, 1.0, 4001)
    edge = np.repeat(curves, u.size)
    t = np.tile(u, curves.size) * paths.length[edge]
    q = paths.eval(edge, t)
    # heading = direction of travel: finite differences of the position along the curve
    dq = np.diff(q[:, :2], axis=0)
    same = edge[1:] == edge[:-1]
    travel = dq[same] / np.linalg.norm(dq[same], axis=1, keepdims=True)
    sign = np.where(paths.direction[edge[1:][same]] > 0, 1.0, -1.0)
    mid = 0.5 * (q[1:, 2:4] + q[:-1, 2:4])[same]
    mid /= np.linalg.norm(mid, axis=1, keepdims=True)
    cos = np.einsum("ij,ij->i", travel, mid) * sign
    assert np.degrees(np.arccos(np.clip(cos.min(), -1, 1))) < 0.5
    # curvature = heading change over arc length, densely
    theta = np.unwrap(np.arctan2(q[:, 3], q[:, 2]))
    arc = np.linalg.norm(dq, axis=1)
    kappa = np.abs(np.diff(theta))[same] / arc[same]
    assert kappa.max() <= apartment.steering.options.max_curvature * 1.01


def test_extracted_and_reversed_pieces_are_the_same_curve(apartment):
    _, _, paths = joined_pairs(apartment, seed=2)
    k = np.arange(len(paths))
    a, b = 0.2 * paths.length, 0.7 * paths.length
    piece = paths.extract(a, b)
    space = apartment.space
    for s in (0.0, 0.3, 1.0):
        inside = piece.eval(k, s * piece.length)
        whole = paths.eval(k, a + s * (b - a))
        assert space.metric.rows(inside, whole).max() < 1e-9
    back = paths.reversed()
    assert (
        space.metric.rows(
            back.eval(k, 0.25 * back.length), paths.eval(k, 0.75 * paths.length)
        ).max()
        < 1e-9
    )
    rebuilt = apartment.steering.paths(paths.Q0, paths.Q1, paths.params)
    np.testing.assert_allclose(rebuilt.length, paths.length, rtol=1e-12)


def test_speed_bound_holds(apartment):
    """No point of the box moves faster than the bound: corners checked densely."""
    _, _, paths = joined_pairs(apartment, seed=3)
    radius = apartment.space.lever_arms[2]
    u = np.linspace(0, 1, 2001)
    for k in range(0, len(paths), 7):
        q = paths.eval(np.full(u.size, k), u * paths.length[k])
        theta = np.unwrap(np.arctan2(q[:, 3], q[:, 2]))
        ds = np.diff(u) * paths.length[k]
        speed = (
            np.linalg.norm(np.diff(q[:, :2], axis=0), axis=1) + radius * np.abs(np.diff(theta))
        ) / ds
        assert speed.max() <= paths.speed_bound()[k] * (1 + 1e-6)


def test_turn_in_place_joins_equal_positions(apartment):
    q0 = apartment.q_start
    q1 = q0.copy()
    q1[2:4] = [0.0, 1.0]
    path = apartment.steering.join(q0, q1)
    assert path.direction[0] == 0 and path.length[0] == pytest.approx(
        apartment.space.rotation_weight * np.pi / 2
    )
    mid = path.eval(np.array([0]), path.length / 2)[0]
    np.testing.assert_allclose(mid[:2], q0[:2])
    assert np.arctan2(mid[3], mid[2]) == pytest.approx(np.pi / 4)


def test_unjoinable_pair_is_a_clear_error(apartment):
    q0 = apartment.q_start
    q1 = q0.copy()
    q1[1] += 0.2  # 20 cm to the side, same heading: an S-bend far beyond the bound
    with pytest.raises(SteeringError, match="curvature .* beyond max_curvature"):
        apartment.steering.join(q0, q1)


def test_bezier_on_a_free_flyer_is_refused():
    with pytest.raises(ProblemError, match="planar root"):
        load_problem("easy", steering="bezier")
    hole = load_problem("easy")
    with pytest.raises(ProblemError, match="planar root"):
        BezierSteering(hole.space)


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"max_curvature": 0}, "max_curvature"),
        ({"handle": 1.5}, "handle"),
        ({"backward_cost": 0.5}, "backward_cost"),
    ],
)
def test_bad_options_are_refused(options, message):
    with pytest.raises(ProblemError, match=message):
        BezierOptions(**options)
