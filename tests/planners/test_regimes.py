"""The paper's three regimes (§3.1), with scripted users read by the planner step by step.

1. the user moves faster than the planner: the tree tracks the device;
2. the user does not move: the planner is the idle-user baseline (same seed, same tree) and
   ``Fa`` shows the way;
3. user and planner at unrelated rates: a device sampled every few planner steps, or many
   device samples per step — both non-blocking, the planner always takes the latest state.
"""

import numpy as np
import pytest

from hpp_irrt import IRRT, RRT, IterationLimit, RRTConnect, StaticUser, UserState
from hpp_irrt.planners import BiIRRT


class ScriptedUser:
    """The user moves along ``line`` (waypoints) at ``speed`` metres per planner step; with
    ``every`` > 1 the device delivers a new sample only every ``every`` steps."""

    def __init__(self, space, line, speed, every=1):
        self.space, self.line, self.speed, self.every = space, np.asarray(line), speed, every
        lengths = space.weighted_norms(space.differences(self.line[:-1], self.line[1:]))
        self.cumulative = np.r_[0.0, np.cumsum(lengths)]
        self.feedback = []

    def at(self, s):
        s = min(s, self.cumulative[-1])
        k = min(np.searchsorted(self.cumulative, s, side="right") - 1, len(self.line) - 2)
        u = (s - self.cumulative[k]) / max(self.cumulative[k + 1] - self.cumulative[k], 1e-12)
        return self.space.interpolate(self.line[k], self.line[k + 1], u)

    def user_state(self, step):
        tick = (step // self.every) * self.every
        q, before = self.at(self.speed * tick), self.at(self.speed * max(tick - 1, 0))
        return UserState(float(tick), q, before, 1.0)

    def publish(self, feedback):
        self.feedback.append(feedback)


def lag(planner, user, steps):
    """Distance from the user to the tree, step by step."""
    planner.start_solve()
    lags = []
    for _ in range(steps):
        planner.step()
        q = user.user_state(planner.stats.steps - 1).q
        lags.append(min(tree.nearest(q)[1] for tree in planner.trees))
    return np.array(lags)


@pytest.mark.parametrize("planner", [IRRT, BiIRRT])
def test_a_fast_user_is_tracked_by_the_tree(hole, planner):
    """The user sweeps the start's side of the wall, away from the goal, at 0.1 m per planner
    step: the guided tree keeps close behind; without the user it does not go there."""
    corner, other = hole.q_start.copy(), hole.q_start.copy()
    corner[:3], other[:3] = [-0.7, -0.8, -0.8], [-0.3, -0.8, 0.8]
    user = ScriptedUser(hole.space, np.array([hole.q_start, corner, other]), speed=0.1)
    guided = lag(planner(hole, seed=0, user=user), user, 30)
    plain = lag(planner(hole, seed=0), user, 30)
    assert np.median(guided[10:]) < 0.5 * np.median(plain[10:])
    assert len(user.feedback) == 30  # Fa published back every step


@pytest.mark.parametrize(("guided", "plain"), [(IRRT, RRT), (BiIRRT, RRTConnect)])
def test_an_idle_user_is_the_plain_baseline_and_fa_points_the_way(hole, guided, plain):
    idle = StaticUser(hole.q_start, activity=0.0)
    a = guided(hole, seed=6, user=idle).solve(IterationLimit(640), stop_on_solution=False)
    b = plain(hole, seed=6).solve(IterationLimit(640), stop_on_solution=False)
    for ta, tb in zip(a.trees, b.trees, strict=True):
        np.testing.assert_array_equal(ta.nodes, tb.nodes)
    fa = idle.feedback.fa
    assert np.linalg.norm(fa) > 0  # the planner shows where its tree is


@pytest.mark.parametrize("every", [1, 7])
def test_unrelated_rates_take_the_latest_state(hole, every):
    far = hole.q_start.copy()
    far[:3] = [-0.7, -0.8, -0.8]
    user = ScriptedUser(hole.space, np.array([hole.q_start, far]), speed=0.05, every=every)
    planner = IRRT(hole, seed=1, user=user)
    planner.start_solve()
    for _ in range(21):
        planner.step()
    steps = [e.step for e in planner.events]
    times = [e.state.t for e in planner.events]
    assert steps == list(range(21))  # one state per planner step, never waited for
    assert times == [(s // every) * every for s in steps]  # the latest sample at each step
    assert len({t for t in times}) == (21 + every - 1) // every
