"""RRT (LaValle 1998): one tree from the start, classical extension by ε, goal bias.

Each ``step()`` is a *round* of ``batch_size`` iterations: ``batch_size`` samples, one
vectorised nearest-neighbour computation for all of them, all their edges validated in
batched collision calls. Samples of a round extend the tree as it was at the start of the
round; with a round of 1 this is the textbook RRT. Rounds amortise Python's per-iteration
overhead so that most of the time is spent in collision checking.

After each round, new nodes within ε of the goal try the edge to the goal.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..steering import StraightSteering
from .base import Planner
from .extension import ExtensionRound, extend
from .tree import Tree


@dataclass
class RRTOptions:
    """Options of :class:`RRT`.

    Attributes:
        extend_step: ε, the longest extension (metric units); ``None``: the problem's.
        goal_bias: probability that a sample is the goal.
        batch_size: iterations per ``step()`` (samples processed together).
    """

    extend_step: float | None = None
    goal_bias: float = 0.05
    batch_size: int = 32


class RRT(Planner):
    """Rapidly-exploring random tree from the start toward the goal."""

    name = "rrt"
    Options = RRTOptions

    def __init__(self, problem, options: RRTOptions | None = None, seed: int = 0) -> None:
        super().__init__(problem, options, seed)
        if problem.q_goal is None:
            raise ValueError(f"{self.name}: problem {problem.name!r} has no goal")
        self.steering = StraightSteering(problem.space)

    def _initial_trees(self) -> list[Tree]:
        tree = Tree(self.problem.space, self.problem.q_start)
        tree.goal_distance[0] = self.problem.space.distance(
            self.problem.q_start, self.problem.q_goal
        )
        return [tree]

    def sample(self, n: int) -> np.ndarray:
        """``n`` samples: uniform, each replaced by the goal with probability ``goal_bias``."""
        Q = self.problem.space.sample(self.rng, n)
        Q[self.rng.random(n) < self.options.goal_bias] = self.problem.q_goal
        return Q

    def extend_round(self) -> ExtensionRound:
        """``batch_size`` iterations: sample, then extend the tree toward every sample."""
        n = self.options.batch_size
        self.stats.iterations += n
        samples = self.sample(n)
        return extend(
            self.problem,
            self.steering,
            self.trees[0],
            samples,
            self.extend_step,
            self.stats.steps,
            self.problem.q_goal,
        )

    def _step(self) -> np.ndarray | None:
        return self.connect_to_goal(self.trees[0], self.extend_round().added)

    def connect_to_goal(self, tree: Tree, new: np.ndarray) -> np.ndarray | None:
        """Try the edges to the goal from new nodes within ε of it; waypoints if one is valid."""
        goal = self.problem.q_goal
        close = new[tree.goal_distance[new] <= self.extend_step]
        if close.size == 0:
            return None
        result = self.problem.path_validation.validate_edges(
            tree.nodes[close], np.repeat(goal[None, :], close.size, 0)
        )
        valid = np.flatnonzero(result.valid)
        if valid.size == 0:
            return None
        parent = int(close[valid[0]])
        if tree.goal_distance[parent] > 0:
            parent = tree.add(goal, parent, self.stats.steps)
            tree.goal_distance[parent] = 0.0
        return tree.nodes[tree.path_to_root(parent)].copy()
