"""The classical extension of RRT, batched, with the paper's classification of outcomes.

For each sample ``q_rand``: the nearest node ``q_near`` (under the tree's distance); the
local path from ``q_near`` heading for ``q_rand`` (``SteeringMethod.toward``: the exact one
where it exists, else one reaching ``q_rand``'s position), cut at length ε; the longest
valid prefix of that piece. The outcome is classified (paper §3.2.5):

- ``COLLISION``: nothing valid (the prefix is shorter than one resolution step);
- ``OBSTACLE``: stopped short by an obstacle at ``q_new``;
- ``ADVANCED``: a full ε step, ``q_rand`` being farther away;
- ``REACHED``: ``q_rand`` itself was reached;
- ``INFEASIBLE``: the steering method cannot join the pair (a Bézier curve beyond its
  curvature bound) — nothing tried, no collision counted.

Labels are updated on the way (paper §3.2.6): ``extensions`` and ``collisions`` (an
obstacle met) of ``q_near``; ``goal_distance`` of each ``q_new``, and one collision for a
``q_new`` that stopped against an obstacle. The edge into ``q_new`` is the valid prefix
itself, stored with the node.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from ..steering.base import SteeringMethod
from .tree import Tree


class Extension(IntEnum):
    COLLISION = 0
    OBSTACLE = 1
    ADVANCED = 2
    REACHED = 3
    INFEASIBLE = 4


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
    tree: Tree,
    steering: SteeringMethod,
    validation,
    Q_rand: np.ndarray,
    step: float,
    iteration: int = 0,
    q_goal: np.ndarray | None = None,
) -> ExtensionRound:
    """Extend ``tree`` toward every row of ``Q_rand`` (nodes added in this round don't serve
    as ``q_near`` of the same round); ``q_goal`` labels new nodes with their distance to it."""
    k = len(Q_rand)
    near, _ = tree.nearest_many(Q_rand)
    paths, joined, _ = steering.toward(tree.nodes[near], Q_rand)
    reached = paths.length <= step
    tried = np.flatnonzero(joined)
    cut = paths.take(tried)
    cut = cut.extract(np.zeros(len(cut)), np.minimum(cut.length, step))
    result = validation.validate(cut)
    progress, full = np.zeros(k), np.zeros(k, dtype=bool)
    progress[tried], full[tried] = result.t, result.valid
    ok = np.zeros(k, dtype=bool)
    ok[tried] = result.t >= min(validation.resolution, 0.5 * step)
    outcome = np.full(k, Extension.COLLISION, dtype=np.int64)
    outcome[~joined] = Extension.INFEASIBLE
    outcome[ok & ~full] = Extension.OBSTACLE
    outcome[ok & full] = Extension.ADVANCED
    outcome[ok & full & reached] = Extension.REACHED
    np.add.at(tree.extensions, near, 1)
    np.add.at(tree.collisions, near, (joined & ~full).astype(np.int64))
    new = np.full(k, -1, dtype=np.int64)
    if ok.any():
        keep = ok[tried]
        params = None
        if steering.n_params:
            kept = cut.take(keep)
            params = kept.extract(np.zeros(len(kept)), result.t[keep]).params
        new[ok] = tree.add_many(result.q[keep], near[ok], iteration, params)
        # q_new of an OBSTACLE outcome lies against an obstacle: it starts with one collision.
        tree.collisions[new[outcome == Extension.OBSTACLE]] = 1
        if q_goal is not None:
            tree.goal_distance[new[ok]] = tree.distance.from_many(result.q[keep], q_goal)
    return ExtensionRound(outcome, near, new)
