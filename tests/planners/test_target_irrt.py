"""The goal-less IRRT toward a moving target (interactive locomotion's planner)."""

from __future__ import annotations

import numpy as np
import pytest

from hpp_irrt.errors import PlanningError
from hpp_irrt.planners import PLANNERS, RRT
from hpp_irrt.planners.target_irrt import TargetIRRT
from hpp_irrt.problem import load_problem
from hpp_irrt.validation.collision import CollisionChecker

STUDY = np.array([8.2, 1.2])


@pytest.fixture(scope="module")
def flat():
    problem = load_problem("apartment_2d", resolution=0.04)
    return problem, problem.make_query(problem.q_start)


def _edges_valid(planner: TargetIRRT) -> bool:
    tree = planner.trees[0]
    parents, children = tree.edges()
    paths, _ = planner.steering.steer(tree.nodes[parents], tree.nodes[children])
    return bool(planner.validation.validate(paths).valid.all())


def _reach(planner: TargetIRRT, target, rounds: int = 200):
    """Plan toward ``target``, 4 steps a call, until it is reached; the last path."""
    planner.set_target(target)
    for _ in range(rounds):
        path = planner.plan(np.inf, max_steps=4)
        if planner.reached:
            break
    return path


def _dense_free(problem, path) -> bool:
    exact = CollisionChecker(problem.space, problem.geometry_model, 0.0, 1)
    return not exact.collisions(path.sample(0.005)).any()


def test_goal_less_queries_are_accepted_and_registered(flat):
    problem, query = flat
    with pytest.raises(PlanningError, match="needs a goal"):
        RRT(problem, query=query)
    planner = TargetIRRT(problem, seed=0, query=query)
    assert PLANNERS["target-irrt"] is TargetIRRT
    path = planner.plan(0.01)  # no target: the root
    assert len(path) == 1 and np.allclose(path.waypoints[0], problem.q_start)


def test_reaches_a_target_across_the_flat_over_iterations(flat):
    problem, query = flat
    planner = TargetIRRT(problem, seed=1, query=query)
    path = _reach(planner, STUDY)
    assert planner.reached
    assert np.allclose(path.waypoints[0], problem.q_start)
    assert np.allclose(path.waypoints[-1], STUDY)
    assert _dense_free(problem, path)
    labels = planner.trees[0].goal_distance[: len(planner.trees[0])]
    assert np.allclose(labels, np.linalg.norm(planner.trees[0].nodes - STUDY, axis=1))


def test_a_moved_target_relabels_the_tree_and_is_joined_from_its_neighbours(flat):
    problem, query = flat
    planner = TargetIRRT(problem, seed=2, query=query)
    planner.set_target([2.6, 5.6])
    planner.plan(np.inf, max_steps=50)
    assert planner.reached
    moved = np.array([2.6, 5.9])
    planner.set_target(moved)  # 0.3 m away, in sight of the old target's node
    tree = planner.trees[0]
    assert planner.reached  # joined at once, no step needed
    assert np.allclose(tree.goal_distance[: tree.n], np.linalg.norm(tree.nodes - moved, axis=1))


def test_reroot_keeps_the_tree_and_its_edges_valid(flat):
    problem, query = flat
    planner = TargetIRRT(problem, seed=3, query=query)
    path = _reach(planner, STUDY)
    n = len(planner.trees[0])
    new_root = path.eval(1.3)
    assert planner.reroot(new_root)
    tree = planner.trees[0]
    assert np.allclose(tree.nodes[0], new_root) and tree.parents[0] == -1
    assert len(tree) in (n, n + 1)  # nothing dropped (the root is new, or was a node)
    assert _edges_valid(planner)
    for i in range(0, len(tree), 17):  # every node still leads to the root
        assert tree.path_to_root(i)[0] == 0
    assert planner.reached
    again = planner.best_path()
    assert np.allclose(again.waypoints[0], new_root) and np.allclose(again.waypoints[-1], STUDY)
    assert _dense_free(problem, again)


def test_prune_keeps_the_budget_and_a_connected_tree(flat):
    problem, query = flat
    options = TargetIRRT.Options(max_nodes=150)
    planner = TargetIRRT(problem, options, seed=4, query=query)
    planner.set_target(STUDY)
    for _ in range(60):
        planner.plan(np.inf, max_steps=4)
    tree = planner.trees[0]
    assert len(tree) <= 150 + 60  # the budget, plus the ancestors of the nodes kept
    assert _edges_valid(planner)
    assert all(tree.path_to_root(i)[0] == 0 for i in range(len(tree)))


def test_a_target_in_an_obstacle_is_never_reached_the_nearest_node_is_walked_to(flat):
    problem, query = flat
    planner = TargetIRRT(problem, seed=5, query=query)
    table = np.array([4.8, 4.0])  # inside the dining table
    planner.set_target(table)
    for _ in range(60):
        path = planner.plan(np.inf, max_steps=4)
    assert not planner.reached
    tree = planner.trees[0]
    nearest = np.min(np.linalg.norm(tree.nodes - table, axis=1))
    assert np.isclose(np.linalg.norm(path.waypoints[-1] - table), nearest)
    assert nearest < 1.5  # it went to the table
    assert _dense_free(problem, path)


def test_a_curved_steering_method_is_refused():
    from hpp_irrt.steering import make_steering

    problem = load_problem("apartment", resolution=0.04)
    bezier = make_steering(problem.space, {"kind": "bezier"})
    with pytest.raises(PlanningError, match="straight"):
        TargetIRRT(problem, query=problem.make_query(problem.q_start), steering=bezier)
