import threading

import numpy as np
import pytest

from hpp_irrt import RRT, IterationLimit, PlanningError, RRTOptions, TimeLimit, load_problem
from hpp_irrt.planners.extension import Extension, adds_prefixes, extend
from hpp_irrt.planners.tree import Tree
from hpp_irrt.steering import StraightSteering
from tests.conftest import assert_path_collision_free


@pytest.mark.parametrize("name", ["easy", "hole"])
@pytest.mark.parametrize("seed", [0, 1])
def test_rrt_solves_shipped_problems_with_collision_free_paths(name, seed):
    problem = load_problem(name)
    solution = RRT(problem, seed=seed).solve(time_limit=60)
    assert solution.solved and solution.stats.solved
    assert_path_collision_free(problem, solution.path.waypoints)
    stats = solution.stats
    assert stats.iterations > 0 and stats.nodes == len(solution.trees[0])
    assert stats.collision_checks > stats.iterations


def test_same_seed_same_tree_other_seed_other_tree(hole):
    trees = [
        RRT(hole, seed=s).solve(IterationLimit(2000), stop_on_solution=False).trees[0]
        for s in (4, 4, 5)
    ]
    np.testing.assert_array_equal(trees[0].nodes, trees[1].nodes)
    np.testing.assert_array_equal(trees[0].parents, trees[1].parents)
    assert len(trees[0]) != len(trees[2]) or not np.array_equal(trees[0].nodes, trees[2].nodes)


def test_step_interface_and_interrupt(hole):
    planner = RRT(hole, RRTOptions(batch_size=8), seed=0)
    with pytest.raises(PlanningError, match="start_solve"):
        planner.step()
    planner.start_solve()
    planner.step()
    assert planner.stats.iterations == 8 and planner.stats.steps == 1
    # interrupt from another thread: solve returns with the tree built so far
    planner = RRT(load_problem("hole", {"hole_size": 0.24}), seed=0)
    timer = threading.Timer(0.3, planner.interrupt)
    timer.start()
    solution = planner.solve(TimeLimit(30))
    timer.join()
    assert not solution.solved and solution.stats.termination == "stopped"
    assert solution.stats.time < 10 and len(solution.trees[0]) > 1


def test_termination_conditions(hole):
    with pytest.raises(PlanningError, match="time limit must be > 0"):
        TimeLimit(0)
    with pytest.raises(PlanningError, match="time limit must be > 0"):
        RRT(hole).solve(time_limit=-1)
    with pytest.raises(PlanningError, match="needs a termination condition"):
        RRT(hole).solve()
    solution = RRT(load_problem("hole", {"hole_size": 0.24}), seed=1).solve(
        IterationLimit(320) | TimeLimit(30)
    )
    assert solution.stats.iterations == 320 and solution.stats.termination == "iteration limit 320"


def test_extension_outcomes_on_a_constructed_case(hole):
    """From in front of the wall: toward the wall → obstacle; into the wall's face → collision;
    a short free step → reached; a long free step → advanced."""
    space, steering = hole.space, StraightSteering(hole.space)
    q_wall = np.array([-0.12 - hole.security_margin - 0.01, 0.5, 0.5, 0, 0, 0, 1])
    q_far = np.array([-0.6, 0.5, 0.5, 0, 0, 0, 1])
    tree = Tree(space, q_wall)
    tree.add(q_far, 0)
    samples = np.array(
        [
            [0.5, 0.5, 0.5, 0, 0, 0, 1],  # behind the wall: nearest is q_wall, the step hits it
            [-0.6, 0.5, 0.45, 0, 0, 0, 1],  # 5 cm from q_far: reached
            [-0.9, -0.5, 0.5, 0, 0, 0, 1],  # 1 m from q_far: advanced by ε
        ]
    )
    samples[0, 0] = -0.05  # the wall's face is at x = -0.05: 1 cm of progress only
    result = extend(tree, steering, hole.path_validation, samples, 0.2, q_goal=hole.q_goal)
    assert list(result.outcome) == [Extension.COLLISION, Extension.REACHED, Extension.ADVANCED]
    assert tree.collisions[0] == 1 and tree.extensions[0] == 1
    far = extend(
        Tree(space, np.array([-0.5, 0.5, 0.5, 0, 0, 0, 1])),
        steering,
        hole.path_validation,
        np.array([[0.5, 0.5, 0.5, 0, 0, 0, 1]]),
        0.6,
    )
    assert far.outcome[0] == Extension.OBSTACLE
    new = far.new[0]
    assert new > 0
    assert np.isfinite(tree.goal_distance[result.new[1]])


def test_an_extension_without_prefixes_adds_only_the_full_steps(hole):
    """``partial="never"`` (OMPL's RRT) adds exactly the nodes of the full steps that
    ``"always"`` (HPP's) adds too, at the same configurations, and nothing for the others."""
    rng = np.random.default_rng(2)
    root = hole.q_start
    samples = hole.space.sample(rng, 64)
    rounds = {}
    for partial in ("always", "never"):
        tree = Tree(hole.space, root)
        rounds[partial] = (
            tree,
            extend(tree, hole.steering, hole.path_validation, samples, 0.6, partial=partial),
        )
    (tree_a, always), (tree_n, never) = rounds["always"], rounds["never"]
    full = np.isin(always.outcome, [Extension.ADVANCED, Extension.REACHED])
    assert (always.outcome == Extension.OBSTACLE).any() and full.any()
    assert not (never.outcome == Extension.OBSTACLE).any()
    np.testing.assert_array_equal(never.new >= 0, full)
    np.testing.assert_array_equal(tree_n.nodes[never.new[full]], tree_a.nodes[always.new[full]])
    assert tree_n.attempts == tree_a.attempts == 64
    assert tree_n.advances == tree_a.advances == full.sum()


def test_adds_prefixes_decides_on_the_tree_s_share_of_full_steps(hole):
    tree = Tree(hole.space, hole.q_start)
    assert adds_prefixes(tree, "always", 0.05) and not adds_prefixes(tree, "never", 0.05)
    tree.attempts, tree.advances = 63, 0
    assert not adds_prefixes(tree, "adaptive", 0.05)  # too few attempts to judge
    tree.attempts, tree.advances = 100, 4
    assert adds_prefixes(tree, "adaptive", 0.05)
    tree.advances = 5
    assert not adds_prefixes(tree, "adaptive", 0.05)


def test_an_adaptive_rrt_adds_prefixes_once_full_steps_become_rare():
    """The silencer (seed 0): full steps only, until fewer than 5 % of the extensions reach
    their end; from then on the rounds add the prefixes of blocked ones."""
    problem = load_problem("silencer")
    planner = RRT(problem, seed=0)
    planner.start_solve()
    tree = planner.trees[0]
    switched = False
    for _ in range(60):
        rare = tree.attempts >= 64 and tree.advances < 0.05 * tree.attempts
        obstacle = (planner.extend_round().outcome == Extension.OBSTACLE).sum()
        assert obstacle == 0 or rare
        switched |= rare and obstacle > 0
    assert switched


def test_bad_extension_options_are_refused():
    with pytest.raises(ValueError, match="partial must be one of"):
        RRTOptions(partial="sometimes")
    with pytest.raises(ValueError, match=r"partial_rate must be in \[0, 1\], got 2"):
        RRTOptions(partial_rate=2)


def test_rrt_trees_search_approximate_nearest_neighbours_by_default(hole):
    planner = RRT(hole, seed=0)
    planner.start_solve()
    assert planner.trees[0]._index.approximation == RRTOptions().nearest_approximation == 0.1
    exact = RRT(hole, RRTOptions(nearest_approximation=0.0), seed=0)
    exact.start_solve()
    assert exact.trees[0]._index.approximation == 0.0
    with pytest.raises(ValueError, match="nearest_approximation must be finite and >= 0"):
        RRTOptions(nearest_approximation=-1)
    assert planner.trees[0].scan == "embedded"
    replayed = RRT(hole, RRTOptions(nearest_scan="exact"), seed=0)
    replayed.start_solve()
    assert replayed.trees[0].scan == "exact"
    with pytest.raises(ValueError, match="nearest_scan must be 'embedded' or 'exact'"):
        RRTOptions(nearest_scan="kd")
