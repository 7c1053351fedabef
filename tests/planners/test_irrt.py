import numpy as np
import pytest

from hpp_irrt import IRRT, RRT, IRRTOptions, IterationLimit, load_problem
from hpp_irrt.interaction import ReplayedUser, StaticUser, UserState
from hpp_irrt.planners.extension import Extension
from hpp_irrt.sampling import SamplingOptions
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
    """On a grown tree: where the tree already covers what the user suggests, guided samples
    fade out; where the user leads beyond it, they are back in full, (1 - β); in between
    the share is (1 - β)·ℓ/σ, ℓ the suggestion's distance to the tree (by brute force)."""
    wide = IRRTOptions(sampling=SamplingOptions(sigma=0.1))  # a spread the offsets can span
    planner = IRRT(hole, wide, seed=0, user=StaticUser(hole.q_start, activity=0.0))
    planner.solve(IterationLimit(800), stop_on_solution=False)  # idle user: RRT's tree
    tree, space = planner.trees[0], hole.space
    nodes = tree.nodes[: len(tree)]
    assert len(tree) > 100 and not planner.stats.solved  # the start side, not the goal
    sampling, guidance = planner.options.sampling, planner.guidance
    full = 1.0 - sampling.uniform_fraction

    def share_and_lead(q_user, q_before):
        guidance.state = UserState(0.0, q_user, q_before, 1.0)
        guidance.update(tree)
        mean = space.integrate(q_user, sampling.gain * guidance.forces.fr)
        lead = min(space.distance(mean, node) for node in nodes)
        return guidance.share(tree), lead

    # users idle on tree nodes: the one whose suggestion lands closest to the tree
    candidates = nodes[:: max(1, len(nodes) // 40)]
    deep = min(candidates, key=lambda q: share_and_lead(q, q)[1])
    covered, lead_covered = share_and_lead(deep, deep)
    ahead, lead_ahead = share_and_lead(hole.q_goal, hole.q_start)  # beyond the wall, leading
    offsets = [
        space.integrate(deep, np.array([0, 0, dz, 0, 0, 0.0])) for dz in np.linspace(0.02, 0.3, 15)
    ]
    between = [share_and_lead(q, deep) for q in offsets]
    partial = [(s, lead) for s, lead in between if 0.0 < lead < sampling.sigma]
    assert lead_covered < 0.25 * sampling.sigma and lead_ahead > sampling.sigma
    assert covered == pytest.approx(full * lead_covered / sampling.sigma) and covered < full / 4
    assert ahead == full
    assert partial, "no offset of the node gave a suggestion within σ of the tree"
    for share, lead in partial + between:
        assert share == pytest.approx(full * min(1.0, lead / sampling.sigma))
    assert covered < min(s for s, _ in partial) <= max(s for s, _ in partial) <= ahead
