"""Nearest neighbours through KD-tree blocks: exact answers, the same as a brute-force scan;
approximate ones, within a few per cent of them."""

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


@pytest.mark.parametrize("n", [50, 700])  # the buffer's scan alone, and with blocks
def test_queries_on_nodes_of_a_scene_hundreds_of_units_across(n):
    """Queries that are nodes themselves, in the centimetre copy of the silencer (lengths of
    hundreds): the rounded lower bound of the node may exceed its rounded distance 0 — the
    node must still be found (a bidirectional IRRT session crashed on it)."""
    problem = load_problem("silencer_x100")
    space = problem.space
    rng = np.random.default_rng(5)
    nodes = space.sample(rng, n)
    on = nodes[rng.integers(0, n, 16)]
    # the same poses turned by 1e-9 rad: |a·b| rounds to 1 − 1 ulp, and 8w²(1 − |a·b|) with
    # w = 61.5 cm/rad (3e-12) exceeds the exact squared distance (4e-15)
    tiny = np.zeros((16, space.nv))
    tiny[:, 3:] = 1e-9 * rng.normal(size=(16, 3))
    Q = np.concatenate([space.integrates(on, tiny), space.sample(rng, 8)])
    idx, dist = NearestNeighbours(space.metric, buffer=256).nearest(Q, nodes)
    brute_idx, brute_dist = _brute(space.metric, nodes, Q)
    np.testing.assert_allclose(dist, brute_dist, rtol=1e-9, atol=1e-9)
    assert dist[:16].max() < 1e-6
    np.testing.assert_array_equal(nodes[idx[:16]], on)
    for q, node in zip(Q[:16], on, strict=True):  # one query at a time, as a planner asks
        i, d = NearestNeighbours(space.metric, buffer=256).nearest(q[None], nodes)
        np.testing.assert_array_equal(nodes[i[0]], node)


@pytest.mark.parametrize("ratio", [1.0, 4.0])
def test_blocks_shrink_by_more_than_the_merge_ratio_and_answers_stay_exact(hole, ratio):
    """Each new block absorbs the blocks at most ``merge_ratio`` times its size: consecutive
    blocks shrink by more than the ratio (few blocks: at most log_r(N / buffer) + 1), and
    the answers are brute force's whatever the blocks."""
    space = hole.space
    rng = np.random.default_rng(14)
    nodes = space.sample(rng, 9000)
    nn = NearestNeighbours(space.metric, buffer=128, merge_ratio=ratio)
    for n in range(500, 9001, 500):  # grown in steps, as a tree is
        Q = space.sample(rng, 16)
        idx, dist = nn.nearest(Q, nodes[:n])
        brute_idx, brute_dist = _brute(space.metric, nodes[:n], Q)
        np.testing.assert_array_equal(dist, brute_dist)
        np.testing.assert_array_equal(idx, brute_idx)
        sizes = [b.size for b in nn._blocks]
        assert all(a > ratio * b for a, b in zip(sizes, sizes[1:], strict=False)), sizes
        assert sum(sizes) == nn.indexed and n - nn.indexed < 128
    assert len(sizes) <= np.log(9000 / 128) / np.log(max(ratio, 2.0)) + 1


def test_a_merge_ratio_below_one_is_refused(hole):
    with pytest.raises(ValueError, match="merge_ratio must be >= 1"):
        NearestNeighbours(hole.space.metric, merge_ratio=0.5)


def test_approximate_answers_are_real_nodes_a_few_per_cent_farther_at_most(hole):
    """``approximation = 0.1``: each answer is a node at its exact distance, never nearer
    than the exact nearest, on average within 2 % of it and at worst within 20 %."""
    space = hole.space
    rng = np.random.default_rng(4)
    centre = space.sample(rng, 1)[0]
    nodes = space.integrates(np.repeat(centre[None, :], 5000, 0), rng.normal(size=(5000, 6)) * 0.3)
    nn = NearestNeighbours(space.metric, buffer=256, approximation=0.1)
    Q = space.sample(rng, 400)
    idx, dist = nn.nearest(Q, nodes)
    assert nn.indexed > 4000  # most nodes in a KD-tree block, searched approximately
    np.testing.assert_allclose(dist, space.metric.rows(nodes[idx], Q))
    _, exact = _brute(space.metric, nodes, Q)
    ratio = dist / exact
    assert (ratio >= 1 - 1e-12).all()
    assert ratio.mean() < 1.02 and ratio.max() < 1.2
    assert (ratio > 1 + 1e-9).any()  # it is approximate: some answers are not the nearest


def test_a_negative_approximation_is_refused(hole):
    with pytest.raises(ValueError, match="approximation must be finite and >= 0, got -0.1"):
        NearestNeighbours(hole.space.metric, approximation=-0.1)


@pytest.mark.parametrize("name", ["hole", "doors"])
def test_approximate_scans_of_a_growing_tree_far_from_the_origin(name):
    """The buffer's approximate scan (embeddings kept as nodes arrive, one matrix product):
    nodes hundreds of metres from the origin, added between queries, answer as a fresh index
    does, mostly with the exact nearest and at worst a few per cent farther."""
    space = load_problem(name).space
    rng = np.random.default_rng(9)
    far = space.sample(rng, 1)[0]
    far[:2] += 300.0  # a scene hundreds of metres across
    nodes = space.integrates(
        np.repeat(far[None, :], 1200, 0), rng.normal(size=(1200, space.nv)) * 0.3
    )
    grown = NearestNeighbours(space.metric, approximation=0.1)
    ratios = []
    for n in (50, 200, 511, 700, 1200):  # the buffer, then a block and a buffer
        Q = space.integrates(np.repeat(far[None, :], 64, 0), rng.normal(size=(64, space.nv)))
        idx, dist = grown.nearest(Q, nodes[:n])
        fresh = NearestNeighbours(space.metric, approximation=0.1)
        np.testing.assert_array_equal(idx, fresh.nearest(Q, nodes[:n])[0])
        np.testing.assert_allclose(dist, space.metric.rows(nodes[idx], Q))
        ratios.append(dist / _brute(space.metric, nodes[:n], Q)[1])
    ratio = np.concatenate(ratios)
    assert (ratio >= 1 - 1e-12).all()
    assert (ratio < 1 + 1e-9).mean() > 0.95 and ratio.max() < 1.1


def test_an_approximate_search_with_the_exact_scan_answers_exactly_within_the_buffer(hole):
    """``scan="exact"`` (records made before the embedded scan): the newest nodes are
    scanned with exact distances, so a tree still inside its buffer gets exact answers."""
    space = hole.space
    rng = np.random.default_rng(2)
    nodes = space.sample(rng, 400)
    Q = space.sample(rng, 100)
    idx, dist = NearestNeighbours(space.metric, approximation=0.1, scan="exact").nearest(Q, nodes)
    exact_idx, exact = _brute(space.metric, nodes, Q)
    np.testing.assert_array_equal(idx, exact_idx)
    np.testing.assert_allclose(dist, exact)
    with pytest.raises(ValueError, match="scan must be 'embedded' or 'exact', got 'kd'"):
        NearestNeighbours(space.metric, approximation=0.1, scan="kd")
