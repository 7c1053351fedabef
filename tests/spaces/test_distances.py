"""Distances: the forward-favouring walking cost, and exact nearest neighbours under each."""

import numpy as np
import pytest

from hpp_irrt import ProblemError, load_problem
from hpp_irrt.planners.tree import Tree
from hpp_irrt.spaces.distances import ForwardDistance, make_distance


@pytest.fixture(scope="module")
def apartment():
    return load_problem("apartment")


def pose(x, y, theta):
    return np.array([x, y, np.cos(theta), np.sin(theta)])


def test_forward_is_cheaper_than_backward_and_sideways(apartment):
    d = ForwardDistance(apartment.space)
    start = pose(5, 4, 0.3)
    ahead = pose(5 + np.cos(0.3), 4 + np.sin(0.3), 0.3)
    behind = pose(5 - np.cos(0.3), 4 - np.sin(0.3), 0.3)
    aside = pose(5 - np.sin(0.3), 4 + np.cos(0.3), 0.3)
    assert d(start, ahead) == pytest.approx(1.0)
    assert d(start, behind) == pytest.approx(d.backward)
    assert d(start, aside) == pytest.approx(d.lateral)
    assert d(start, pose(5, 4, 0.3 + 0.5)) == pytest.approx(0.5 * d.rotation_weight)
    assert not d.symmetric and d.reversed()(ahead, start) == pytest.approx(1.0)


def test_defaults_come_from_the_walker_speeds(apartment):
    d = ForwardDistance.from_speeds(
        apartment.space, forward=1.5, backward=0.5, lateral=0.3, angular=1.0
    )
    assert (d.rotation_weight, d.backward, d.lateral) == pytest.approx((1.5, 3.0, 5.0))
    default = ForwardDistance(apartment.space)
    assert (default.rotation_weight, default.backward, default.lateral) == (
        d.rotation_weight,
        d.backward,
        d.lateral,
    )


@pytest.mark.parametrize("kind", ["weighted", "forward"])
def test_nearest_neighbours_equal_brute_force(apartment, kind):
    space = apartment.space
    distance = make_distance(space, {"kind": kind})
    rng = np.random.default_rng(4)
    for reverse in (False, True):
        dist = distance.reversed() if reverse else distance
        tree = Tree(space, apartment.q_start, dist)
        for _ in range(4):  # blocks of the logarithmic index get built and merged
            tree.add_many(space.sample(rng, 700), np.zeros(700, dtype=int))
            queries = space.sample(rng, 30)
            idx, best = tree.nearest_many(queries)
            brute = dist.pairwise(tree.nodes, queries)  # d(node → query)
            np.testing.assert_array_equal(best, brute.min(axis=0))
            np.testing.assert_array_equal(idx, brute.argmin(axis=0))
            k_idx, k_d = tree.k_nearest(queries[0], 10)
            order = np.lexsort((np.arange(len(tree)), brute[:, 0]))[:10]
            np.testing.assert_array_equal(k_idx, order)
        assert tree._index.indexed > 0


def test_embedding_bounds_the_distance_from_below(apartment):
    space = apartment.space
    rng = np.random.default_rng(5)
    A, B = space.sample(rng, 2000), space.sample(rng, 2000)
    for distance in (space.metric, ForwardDistance(space), ForwardDistance(space, 0.4, 1.5, 0.8)):
        ea, _ = distance.embedding(A, False)
        eb, _ = distance.embedding(B, False)
        low = np.linalg.norm(ea - eb, axis=1)
        assert np.all(low <= np.minimum(distance.rows(A, B), distance.rows(B, A)) + 1e-12)


@pytest.mark.parametrize("bad", [{"backward": 0}, {"lateral": -1}, {"rotation_weight": np.nan}])
def test_bad_coefficients_are_refused(apartment, bad):
    with pytest.raises(ProblemError, match=list(bad)[0]):
        ForwardDistance(apartment.space, **bad)


def test_forward_distance_needs_a_planar_root():
    with pytest.raises(ProblemError, match="planar root"):
        load_problem("easy", distance="forward")
    with pytest.raises(ProblemError, match="unknown distance"):
        load_problem("easy", distance="manhattan")


@pytest.mark.parametrize("name", ["hole", "apartment"])
def test_the_scalar_weighted_distance_is_the_batched_one(name):
    """``d(a, b)`` of two configurations (scalar arithmetic, the device loop's) equals the
    batched formula, on random pairs, near pairs and near-antipodal rotations."""
    space = load_problem(name).space
    distance = make_distance(space, {"kind": "weighted"})
    rng = np.random.default_rng(7)
    A = space.sample(rng, 500)
    near = space.integrates(A, 1e-7 * rng.standard_normal((500, space.nv)))
    axes = np.eye(space.nv)[rng.integers(0, space.nv, 500)]
    half_turn = space.integrates(A, np.pi * 0.999 * axes)
    for B in (space.sample(rng, 500), near, half_turn):
        scalar = np.array([distance(a, b) for a, b in zip(A, B, strict=True)])
        np.testing.assert_allclose(scalar, distance.rows(A, B), rtol=1e-12, atol=1e-15)
