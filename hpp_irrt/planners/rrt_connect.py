"""RRT-Connect (Kuffner & LaValle 2000): two trees, one from the start and one from the goal.

Each ``step()`` is a round: ``batch_size`` samples extend the active tree by ε (batched,
as in :mod:`.rrt`); then the other tree greedily *connects* toward every new node — the
whole edge from its nearest node is validated (in chunks, so an edge stops at its first
collision) and nodes are added every ε along the longest valid prefix. An edge validated
to its end joins the trees. The trees then swap roles.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..steering import StraightSteering
from .base import Planner
from .extension import extend
from .tree import Tree


@dataclass
class RRTConnectOptions:
    """Options of :class:`RRTConnect`.

    Attributes:
        extend_step: ε, the longest extension (metric units); ``None``: the problem's.
        batch_size: samples per ``step()``.
    """

    extend_step: float | None = None
    batch_size: int = 32


class RRTConnect(Planner):
    """Bidirectional RRT with greedy connection."""

    name = "rrtconnect"
    Options = RRTConnectOptions

    def __init__(self, problem, options: RRTConnectOptions | None = None, seed: int = 0) -> None:
        super().__init__(problem, options, seed)
        if problem.q_goal is None:
            raise ValueError(f"{self.name}: problem {problem.name!r} has no goal")
        self.steering = StraightSteering(problem.space)
        self._active = 0

    def _initial_trees(self) -> list[Tree]:
        self._active = 0
        space = self.problem.space
        return [Tree(space, self.problem.q_start), Tree(space, self.problem.q_goal)]

    def _step(self) -> np.ndarray | None:
        space, eps = self.problem.space, self.extend_step
        a, b = self._active, 1 - self._active
        self._active = b
        tree_a, tree_b = self.trees[a], self.trees[b]
        n = self.options.batch_size
        self.stats.iterations += n
        new = extend(
            self.problem, self.steering, tree_a, space.sample(self.rng, n), eps, self.stats.steps
        ).added
        if new.size == 0:
            return None
        Q_new = tree_a.nodes[new]
        near, _ = tree_b.nearest_many(Q_new)
        result = self.problem.path_validation.validate_edges(tree_b.nodes[near], Q_new)
        joined = np.flatnonzero(result.valid)
        if joined.size:
            k = int(joined[0])
            path_a = tree_a.nodes[tree_a.path_to_root(int(new[k]))]
            path_b = tree_b.nodes[tree_b.path_to_root(int(near[k]))]
            waypoints = np.concatenate([path_a, path_b[::-1]])
            return (waypoints if a == 0 else waypoints[::-1]).copy()
        self._grow_along(tree_b, near, Q_new, result.t * result.length, result.length)
        return None

    def _grow_along(self, tree: Tree, near, Q_to, valid_length, length) -> None:
        """Add nodes every ε along the valid prefix of each edge near → Q_to (greedy connect)."""
        eps, space = self.extend_step, self.problem.space
        min_progress = min(self.problem.resolution, 0.5 * eps)
        Q_near = tree.nodes[near].copy()
        for k in np.flatnonzero(valid_length >= min_progress):
            s = np.arange(eps, valid_length[k], eps)
            s = (
                np.append(s, valid_length[k])
                if valid_length[k] - (s[-1] if s.size else 0) >= min_progress
                else s
            )
            if s.size == 0:
                continue
            points = space.interpolates(
                np.repeat(Q_near[k : k + 1], s.size, 0),
                np.repeat(Q_to[k : k + 1], s.size, 0),
                s / length[k],
            )
            parent = int(near[k])
            for q in points:
                parent = tree.add(q, parent, self.stats.steps)
        return None
