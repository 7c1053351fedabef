"""The classical extension of RRT, batched, with the paper's classification of outcomes.

For each sample ``q_rand``: the nearest node ``q_near``; the target at most ε from
``q_near`` toward ``q_rand`` (steering method); the longest valid prefix of that edge. The
outcome is classified (paper §3.2.5):

- ``COLLISION``: nothing valid (the prefix is shorter than one resolution step);
- ``OBSTACLE``: stopped short by an obstacle at ``q_new``;
- ``ADVANCED``: a full ε step, ``q_rand`` being farther away;
- ``REACHED``: ``q_rand`` itself was reached.

Labels are updated on the way (paper §3.2.6): ``extensions`` and ``collisions`` (an
obstacle met) of ``q_near``; ``goal_distance`` of each ``q_new``, and one collision for a
``q_new`` that stopped against an obstacle.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from ..problem import Problem
from ..steering import SteeringMethod
from .tree import Tree


class Extension(IntEnum):
    COLLISION = 0
    OBSTACLE = 1
    ADVANCED = 2
    REACHED = 3


@dataclass
class ExtensionRound:
    """Result of extending a tree toward K samples."""

    outcome: np.ndarray  # (K,) Extension values
    near: np.ndarray  # (K,) index of q_near
    new: np.ndarray  # (K,) index of q_new in the tree, -1 where nothing was added

    @property
    def added(self) -> np.ndarray:
        return self.new[self.new >= 0]


def extend(
    problem: Problem,
    steering: SteeringMethod,
    tree: Tree,
    Q_rand: np.ndarray,
    step: float,
    iteration: int = 0,
    q_goal: np.ndarray | None = None,
) -> ExtensionRound:
    """Extend ``tree`` toward every row of ``Q_rand`` (nodes added in this round don't serve
    as ``q_near`` of the same round)."""
    near, _ = tree.nearest_many(Q_rand)
    Q_near = tree.nodes[near]
    targets, reached = steering.extend(Q_near, Q_rand, step)
    result = problem.path_validation.validate_edges(Q_near, targets)
    progress = result.t * result.length
    ok = progress >= min(problem.resolution, 0.5 * step)
    outcome = np.full(len(Q_rand), Extension.COLLISION, dtype=np.int64)
    outcome[ok & (result.t < 1.0)] = Extension.OBSTACLE
    outcome[ok & (result.t >= 1.0)] = Extension.ADVANCED
    outcome[ok & (result.t >= 1.0) & reached] = Extension.REACHED
    np.add.at(tree.extensions, near, 1)
    np.add.at(tree.collisions, near, (result.t < 1.0).astype(np.int64))
    new = np.full(len(Q_rand), -1, dtype=np.int64)
    if ok.any():
        new[ok] = tree.add_many(result.q[ok], near[ok], iteration)
        # q_new of an OBSTACLE outcome lies against an obstacle: it starts with one collision.
        blocked = outcome == Extension.OBSTACLE
        tree.collisions[new[blocked]] = 1
        if q_goal is not None:
            tree.goal_distance[new[ok]] = problem.space.distances(q_goal, result.q[ok])
    return ExtensionRound(outcome, near, new)
