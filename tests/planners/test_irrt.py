import numpy as np

from hpp_irrt import IRRT, RRT, IterationLimit, load_problem
from hpp_irrt.interaction import ReplayedUser, StaticUser, UserState
from hpp_irrt.planners.extension import Extension
from tests.conftest import assert_path_collision_free


def test_idle_user_gives_rrts_tree_exactly(hole):
    rrt = RRT(hole, seed=7).solve(IterationLimit(3200), stop_on_solution=False)
    irrt = IRRT(hole, seed=7, user=StaticUser(hole.q_start, activity=0.0)).solve(
        IterationLimit(3200), stop_on_solution=False
    )
    np.testing.assert_array_equal(rrt.trees[0].nodes, irrt.trees[0].nodes)
    assert rrt.stats.collision_checks == irrt.stats.collision_checks
    assert rrt.stats.nodes == irrt.stats.nodes


class Walker:
    """A scripted user walking through the hole (one state per step)."""

    def __init__(self, problem, steps=60):
        self.problem = problem
        self.path = problem.space.interpolates(
            np.repeat(problem.q_start[None], steps, 0),
            np.repeat(problem.q_goal[None], steps, 0),
            np.linspace(0, 1, steps),
        )
        self.feedback = []

    def user_state(self, step):
        k = min(step, len(self.path) - 1)
        # moving: activity 1; arrived: it decays to 0 over 30 steps, as the device loop does
        activity = float(np.clip(1.0 - (step - (len(self.path) - 1)) / 30, 0.0, 1.0))
        return UserState(0.1 * step, self.path[k], self.path[max(k - 5, 0)], activity)

    def publish(self, feedback):
        self.feedback.append(feedback)


def test_guided_irrt_solves_hole_with_valid_path():
    problem = load_problem("hole", {"hole_size": 0.30})
    user = Walker(problem)
    # deterministic (seeded planner, scripted user): with seed 1 the tree follows the walker
    # through the hole within its 60 steps
    planner = IRRT(problem, seed=1, user=user)
    solution = planner.solve(time_limit=60)
    assert solution.solved
    assert_path_collision_free(problem, solution.path.waypoints)
    assert len(user.feedback) == solution.stats.steps
    assert planner.outcomes[Extension.REACHED] > 0 and planner.outcomes[Extension.COLLISION] > 0
    # the published Fa points from q_user to the labelled centre of mass
    f = user.feedback[-1]
    np.testing.assert_allclose(problem.space.integrate(f.q_user, f.fa), f.com, atol=1e-9)


def test_replayed_events_give_the_same_tree():
    problem = load_problem("hole")
    live = IRRT(problem, seed=3, user=Walker(problem))
    first = live.solve(IterationLimit(1600), stop_on_solution=False)
    again = IRRT(problem, seed=3, user=ReplayedUser(live.events))
    second = again.solve(IterationLimit(1600), stop_on_solution=False)
    np.testing.assert_array_equal(first.trees[0].nodes, second.trees[0].nodes)
    np.testing.assert_array_equal(first.trees[0].parents, second.trees[0].parents)


def test_guidance_fades_where_the_tree_already_is(hole):
    """A user sitting on a tree node gets no guided samples; one far ahead gets (1 - β)."""
    planner = IRRT(hole, seed=0, user=StaticUser(hole.q_start, activity=1.0))
    planner.start_solve()
    planner.step()
    guidance, tree = planner.guidance, planner.trees[0]
    guidance.state = UserState(0.0, hole.q_start, hole.q_start, 1.0)
    assert guidance.share(tree) == 0.0
    guidance.state = UserState(0.0, hole.q_goal, hole.q_goal, 1.0)
    guidance.update(tree)
    beta = planner.options.sampling.uniform_fraction
    assert guidance.share(tree) == 1.0 - beta
