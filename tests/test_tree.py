import numpy as np

from hpp_irrt.tree import Tree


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
