import numpy as np
import pytest

from hpp_irrt import IterationLimit, RandomShortcut, RRTConnect, load_problem
from tests.conftest import assert_path_collision_free


@pytest.mark.parametrize("name", ["easy", "hole"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_rrtconnect_solves_and_shortcut_keeps_path_valid(name, seed):
    problem = load_problem(name)
    solution = RRTConnect(problem, seed=seed).solve(time_limit=60)
    assert solution.solved
    assert_path_collision_free(problem, solution.path.waypoints)
    shorter = RandomShortcut(problem, seed=seed).optimize(solution.path)
    assert shorter.length <= solution.path.length + 1e-12
    assert_path_collision_free(problem, shorter.waypoints)


def test_same_seed_same_trees(hole):
    a = RRTConnect(hole, seed=3).solve(IterationLimit(640), stop_on_solution=False)
    b = RRTConnect(hole, seed=3).solve(IterationLimit(640), stop_on_solution=False)
    for ta, tb in zip(a.trees, b.trees, strict=True):
        np.testing.assert_array_equal(ta.nodes, tb.nodes)


def test_planar_problem(tmp_path):
    problem = load_problem("apartment")
    solution = RRTConnect(problem, seed=0).solve(time_limit=60)
    assert solution.solved
    assert_path_collision_free(problem, solution.path.waypoints)


def _recorded_validations(planner) -> list:
    """The local paths of each of ``planner``'s validation calls, appended as it steps."""
    validate = planner.validation.validate
    calls = []

    def recording(paths, prefix="longest"):
        calls.append(paths)
        return validate(paths, prefix)

    planner.validation.validate = recording
    return calls


@pytest.mark.parametrize("targets", [1, 4])
def test_connect_goes_toward_the_new_nodes_nearest_to_the_other_tree(hole, targets):
    """A round's connection validates at most ``connect_targets`` local paths, toward the
    new nodes of the active tree that are nearest to the other tree."""
    options = RRTConnect.Options(connect_targets=targets, try_direct=False)
    planner = RRTConnect(hole, options, seed=2)
    planner.start_solve()
    calls = _recorded_validations(planner)
    for _ in range(6):
        calls.clear()
        size_b = len(planner.trees[1 - planner._active])
        before = len(planner.trees[planner._active])
        if planner.step():
            break
        tree_a = planner.trees[1 - planner._active]  # the trees swapped after the step
        tree_b = planner.trees[planner._active]
        new = np.arange(before, len(tree_a))
        if new.size <= targets:
            continue
        assert len(calls) == 2  # the extension, then the connection
        connect = calls[1]
        assert len(connect) <= targets
        # the targets are the new nodes nearest to tree b as it was before connecting
        old_b = tree_b.nodes[:size_b]
        gaps = np.array([np.min(hole.distance.from_many(old_b, q)) for q in tree_a.nodes[new]])
        nearest = np.sort(np.argsort(gaps, kind="stable")[:targets])
        np.testing.assert_allclose(connect.Q1, tree_a.nodes[new[nearest]][: len(connect)])


def test_grown_trees_take_larger_rounds_and_fewer_connections(hole):
    """Once both trees have ``grown_nodes`` nodes, a round takes ``grown_batch_size``
    samples and connects toward at most ``grown_connect_targets`` new nodes; before, the
    ordinary round (every new node)."""
    options = RRTConnect.Options(
        try_direct=False, grown_nodes=40, grown_batch_size=48, grown_connect_targets=2
    )
    planner = RRTConnect(hole, options, seed=1)
    planner.start_solve()
    calls = _recorded_validations(planner)
    seen = set()
    for _ in range(40):
        calls.clear()
        grown = min(len(t) for t in planner.trees) >= 40
        before = len(planner.trees[planner._active])
        iterations = planner.stats.iterations
        if planner.step():
            break
        assert planner.stats.iterations - iterations == (48 if grown else 32)
        assert len(calls[0]) <= (48 if grown else 32)  # the extension
        added = len(planner.trees[1 - planner._active]) - before
        if len(calls) == 2:  # the connection: every new node, or the 2 nearest
            assert len(calls[1]) == (min(added, 2) if grown else added)
        seen.add(grown)
    assert seen == {False, True}


@pytest.mark.parametrize(
    "bad", [{"grown_nodes": 0}, {"grown_batch_size": 0}, {"grown_connect_targets": -1}]
)
def test_bad_round_options_are_refused(bad):
    key = next(iter(bad))
    with pytest.raises(ValueError, match=key):
        RRTConnect.Options(**bad)
