"""Exact nearest neighbours through KD-tree blocks: the same answers as a brute-force scan."""

from __future__ import annotations

import numpy as np
import pytest

from hpp_irrt import load_problem
from hpp_irrt.spaces.nearest import NearestNeighbours


@pytest.fixture(scope="module")
def hole():
    return load_problem("hole")


def _brute(distance, nodes, Q):
    D = distance.pairwise(nodes, Q)  # (N, K): d(node → query)
    return D.argmin(axis=0), D.min(axis=0)


def test_clustered_nodes_and_far_queries_match_brute_force(hole):
    """A tree-like cluster of nodes queried from far away: the embedded k nearest do not
    settle the query at once, the search asks again with more neighbours."""
    space = hole.space
    rng = np.random.default_rng(11)
    centre = space.sample(rng, 1)[0]
    nodes = space.integrates(np.repeat(centre[None, :], 6000, 0), rng.normal(size=(6000, 6)) * 0.05)
    nn = NearestNeighbours(space.metric, buffer=256)
    for n in (300, 1100, 3000, 6000):  # several blocks, and a buffer, at each size
        Q = np.concatenate([space.sample(rng, 40), nodes[rng.integers(0, n, 8)]])
        idx, dist = nn.nearest(Q, nodes[:n])
        brute_idx, brute_dist = _brute(space.metric, nodes[:n], Q)
        np.testing.assert_array_equal(dist, brute_dist)
        np.testing.assert_array_equal(idx, brute_idx)
    assert len(nn._blocks) > 1


def test_duplicate_nodes_answer_the_lowest_index(hole):
    space = hole.space
    rng = np.random.default_rng(12)
    base = space.sample(rng, 700)
    nodes = np.concatenate([base, base, base])  # every node three times, in three blocks
    nn = NearestNeighbours(space.metric, buffer=512)
    Q = np.concatenate([space.sample(rng, 30), base[:10]])
    idx, dist = nn.nearest(Q, nodes)
    brute_idx, brute_dist = _brute(space.metric, nodes, Q)
    np.testing.assert_array_equal(dist, brute_dist)
    np.testing.assert_array_equal(idx, brute_idx)
    assert idx.max() < 700


def test_planar_space_matches_brute_force():
    space = load_problem("apartment").space
    rng = np.random.default_rng(13)
    nodes = space.sample(rng, 5000)
    nn = NearestNeighbours(space.metric, buffer=128, k=1)
    Q = space.sample(rng, 64)
    idx, dist = nn.nearest(Q, nodes)
    brute_idx, brute_dist = _brute(space.metric, nodes, Q)
    np.testing.assert_array_equal(dist, brute_dist)
    np.testing.assert_array_equal(idx, brute_idx)
