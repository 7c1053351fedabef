"""RRT (LaValle 1998): one tree from the start, classical extension by ε, goal bias.

Each ``step()`` is a *round* of ``batch_size`` iterations: ``batch_size`` samples, one
vectorised nearest-neighbour computation for all of them, all their edges validated in
batched collision calls. Samples of a round extend the tree as it was at the start of the
round; with a round of 1 this is the textbook RRT. Rounds amortise Python's per-iteration
overhead so that most of the time is spent in collision checking.

After each round, new nodes within ε of the goal (under the planner's distance) try the
local path to the goal. The first step tries the direct local path from start to goal.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..steering.path import Path
from .base import Planner
from .extension import ExtensionRound, GrowthOptions, extend
from .tree import Tree


@dataclass
class RRTOptions(GrowthOptions):
    """Options of :class:`RRT` (with :class:`~.extension.GrowthOptions`).

    Attributes:
        extend_step: ε, the longest extension (metric units); ``None``: the problem's.
        goal_bias: probability that a sample is the goal.
        batch_size: iterations per ``step()`` (samples processed together).
        try_direct: whether the first step tries the direct local path to the goal.
        goal_radius: new nodes this close to the goal (under the planner's distance) try the
            local path to it; ``None``: ε, or 3ε with a steering method whose extensions
            arrive at a sample's position rather than its configuration (Bézier).
    """

    extend_step: float | None = None
    goal_bias: float = 0.05
    batch_size: int = 32
    try_direct: bool = True
    goal_radius: float | None = None


class RRT(Planner):
    """Rapidly-exploring random tree from the start toward the goal."""

    name = "rrt"
    Options = RRTOptions

    def _initial_trees(self) -> list[Tree]:
        tree = self.new_tree(self.query.start)
        if self.query.goal is not None:
            tree.goal_distance[0] = self.distance(self.query.start, self.query.goal)
        return [tree]

    def sample(self, n: int) -> np.ndarray:
        """``n`` samples: uniform, each replaced by the goal with probability ``goal_bias``."""
        Q = self.problem.space.sample(self.rng, n)
        if self.query.goal is not None:
            Q[self.rng.random(n) < self.options.goal_bias] = self.query.goal
        return Q

    def extend_round(self) -> ExtensionRound:
        """``batch_size`` iterations: sample, then extend the tree toward every sample."""
        n = self.options.batch_size
        self.stats.iterations += n
        samples = self.sample(n)
        return extend(
            self.trees[0],
            self.steering,
            self.validation,
            samples,
            self.extend_step,
            self.stats.steps,
            self.query.goal,
            self.options.partial,
            self.options.partial_rate,
        )

    def _step(self) -> Path | None:
        return self.connect_to_goal(self.trees[0], self.extend_round().added)

    def connect_to_goal(self, tree: Tree, new: np.ndarray) -> Path | None:
        """Try the local paths to the goal from new nodes within ε of it; the solution if
        one is valid."""
        goal = self.query.goal
        if goal is None:
            return None
        radius = self.options.goal_radius
        if radius is None:
            radius = self.extend_step * (3.0 if self.steering.free_headings else 1.0)
        close = new[tree.goal_distance[new] <= radius]
        if close.size == 0:
            return None
        paths, joined = self.steering.steer(
            tree.nodes[close], np.repeat(goal[None, :], close.size, 0)
        )
        close, paths = close[joined], paths.take(joined)
        if close.size == 0:
            return None
        valid = np.flatnonzero(self.validation.validate(paths, "none").valid)
        if valid.size == 0:
            return None
        parent = int(close[valid[0]])
        if tree.goal_distance[parent] > 0:
            params = paths.take(valid[:1]).params[0]
            parent = tree.add(goal, parent, self.stats.steps, params)
            tree.goal_distance[parent] = 0.0
        return self.tree_path(tree, parent)
