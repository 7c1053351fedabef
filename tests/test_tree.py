import numpy as np

from hpp_irrt.planners.tree import Tree


def test_nearest_and_k_nearest_match_brute_force(hole):
    space = hole.space
    rng = np.random.default_rng(7)
    tree = Tree(space, hole.q_start, capacity=4)
    Q = space.sample(rng, 500)
    tree.add_many(Q, np.zeros(500, dtype=int))
    assert len(tree) == 501 and tree.nodes.shape == (501, 7)
    queries = space.sample(rng, 20)
    idx, dist = tree.nearest_many(queries)
    for q, i, d in zip(queries, idx, dist, strict=True):
        brute = [space.distance(q, node) for node in tree.nodes]
        assert i == int(np.argmin(brute)) and abs(d - min(brute)) < 1e-6
    k_idx, k_dist = tree.k_nearest(queries[0], 10)
    brute = np.array([space.distance(queries[0], node) for node in tree.nodes])
    np.testing.assert_array_equal(k_idx, np.argsort(brute)[:10])
    assert np.all(np.diff(k_dist) >= 0)


def test_path_to_root_and_edges(hole):
    tree = Tree(hole.space, hole.q_start)
    a = tree.add(hole.q_goal, 0)
    b = tree.add(hole.q_start, a)
    np.testing.assert_array_equal(tree.path_to_root(b), [0, a, b])
    parent, child = tree.edges()
    np.testing.assert_array_equal(parent, [0, a])
    np.testing.assert_array_equal(child, [a, b])


def test_kd_tree_queries_are_exact_on_big_trees(hole):
    """Past min_brute nodes the KD-tree answers; results equal brute force exactly."""
    space = hole.space
    rng = np.random.default_rng(8)
    tree = Tree(space, hole.q_start)
    for _ in range(6):  # grow in bursts: KD-tree rebuilds, recent nodes searched by brute force
        tree.add_many(space.sample(rng, 1500), np.zeros(1500, dtype=int))
        queries = np.concatenate([space.sample(rng, 40), tree.nodes[rng.integers(0, len(tree), 5)]])
        idx, dist = tree.nearest_many(queries)
        D = space.metric.pairwise(tree.nodes, queries).T
        np.testing.assert_array_equal(dist, D.min(axis=1))  # the same formula: bit-exact
        np.testing.assert_array_equal(idx, D.argmin(axis=1))
        k_idx, k_dist = tree.k_nearest(queries[0], 10)
        np.testing.assert_array_equal(k_dist, np.sort(D[0])[:10])
    assert tree._index.indexed > 0 and len(tree._index._blocks) > 1


def test_kd_tree_on_the_planar_space():
    from hpp_irrt import load_problem

    problem = load_problem("apartment")
    space = problem.space
    rng = np.random.default_rng(9)
    tree = Tree(space, problem.q_start)
    tree.add_many(space.sample(rng, 5000), np.zeros(5000, dtype=int))
    queries = space.sample(rng, 50)
    _, dist = tree.nearest_many(queries)
    np.testing.assert_array_equal(dist, space.metric.pairwise(tree.nodes, queries).min(axis=0))


def test_near_ties_are_resolved_exactly(hole):
    """Nodes 1e-7 m apart: the brute-force and KD-tree paths rank them as row-wise
    distances do (no cancellation in the pairwise formula)."""
    space = hole.space
    rng = np.random.default_rng(10)
    base = space.sample(rng, 1)[0]
    offsets = rng.normal(size=(3000, 3)) * 1e-7
    Q = np.repeat(base[None, :], 3000, axis=0)
    Q[:, :3] += offsets
    tree = Tree(space, Q[0])
    tree.add_many(Q[1:], np.zeros(2999, dtype=int))
    queries = Q[rng.integers(0, 3000, 20)].copy()
    queries[:, :3] += rng.normal(size=(20, 3)) * 1e-7
    idx, dist = tree.nearest_many(queries)
    rows = space.metric.rows(tree.nodes[idx], queries)
    np.testing.assert_array_equal(dist, rows)
    exact = np.array([np.min(space.metric.to_many(q, tree.nodes)) for q in queries])
    np.testing.assert_array_equal(dist, exact)
