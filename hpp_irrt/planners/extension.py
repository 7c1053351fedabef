"""The classical extension of RRT, batched, with the paper's classification of outcomes.

For each sample ``q_rand``: the nearest node ``q_near`` (under the tree's distance); the
local path from ``q_near`` heading for ``q_rand`` (``SteeringMethod.toward``: the exact one
where it exists, else one reaching ``q_rand``'s position), cut at length ε; the longest
valid prefix of that piece. The outcome is classified (paper §3.2.5):

- ``COLLISION``: nothing valid (the prefix is shorter than one resolution step, or the
  piece is not valid to its end and the round adds no prefixes);
- ``OBSTACLE``: stopped short by an obstacle at ``q_new``;
- ``ADVANCED``: a full ε step, ``q_rand`` being farther away;
- ``REACHED``: ``q_rand`` itself was reached;
- ``INFEASIBLE``: the steering method cannot join the pair (a Bézier curve beyond its
  curvature bound) — nothing tried, no collision counted.

Labels are updated on the way (paper §3.2.6): ``extensions`` and ``collisions`` (an
obstacle met) of ``q_near``; ``goal_distance`` of each ``q_new``, and one collision for a
``q_new`` that stopped against an obstacle. The edge into ``q_new`` is the valid prefix
itself, stored with the node.

Prefixes of blocked extensions (:data:`Partial`)
    HPP's RRT adds the valid prefix of a blocked extension (``"always"``); OMPL's adds
    nothing (``"never"``): a full ε step or no node. Without prefixes the validation only
    needs to know whether each piece is valid, and an invalid one mostly stops at one check
    of its end (:data:`~hpp_irrt.validation.base.Prefix` ``"none"``), where its longest
    prefix costs a gallop along it and a descent to the contact: 2–4× fewer checks and
    less time on open problems. But where full steps rarely fit, the tree only creeps
    forward by prefixes. ``"adaptive"`` (the default of RRT and RRT-Connect) adds them only
    while fewer than ``rate`` of the tree's extensions have been valid to their end (after
    64 attempts). RRT, 6 seeds, one run at a time, median time (checks), always →
    adaptive: apartment 0.27 s (16.3 k) → 0.16 s (6.4 k), doors 1.22 s (68 k) → 0.44 s
    (22 k), crate 4.8 s (254 k) → 1.6 s (66 k), puzzle_mesh 5.5 s (184 k) → 1.4 s (38 k),
    slot 4.1 s (153 k) → 3.2 s (114 k), the silencer 3.3 s (80 k) → 2.2 s (53 k: its
    trees switch to prefixes after about 35 rounds), hole 0.26 1/6 → 2/6 solved in 10 s.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum
from typing import Literal

import numpy as np

from ..spaces.nearest import SCANS
from ..steering.base import SteeringMethod
from .tree import Tree


class Extension(IntEnum):
    COLLISION = 0
    OBSTACLE = 1
    ADVANCED = 2
    REACHED = 3
    INFEASIBLE = 4


#: Whether a blocked extension adds its valid prefix (module docstring).
Partial = Literal["always", "never", "adaptive"]
PARTIALS = ("always", "never", "adaptive")

#: attempts before an adaptive tree's rate of full steps decides
WARMUP_ATTEMPTS = 64


def adds_prefixes(tree: Tree, partial: Partial, rate: float) -> bool:
    """Whether this round's blocked extensions of ``tree`` add their valid prefix."""
    if partial == "adaptive":
        return tree.attempts >= WARMUP_ATTEMPTS and tree.advances < rate * tree.attempts
    return partial == "always"


@dataclass
class GrowthOptions:
    """How a planner's trees grow, shared by the options of RRT and RRT-Connect.

    Attributes:
        partial: whether an extension stopped by an obstacle adds its valid prefix:
            ``"always"`` (HPP), ``"never"`` (OMPL) or ``"adaptive"``, only while fewer than
            ``partial_rate`` of the tree's extensions reach their end (module docstring).
        partial_rate: the share of full steps below which an adaptive tree adds prefixes.
        nearest_approximation: ``ε`` of the trees' nearest-neighbour search: the node found
            is the ``(1 + ε)``-approximate nearest in the search's embedding, 0.4 % farther
            than the exact nearest on average at ``ε = 0.1``, and the search at 100 k nodes
            2.7× faster (:mod:`hpp_irrt.spaces.nearest`); 0: exact.
        nearest_scan: how that approximate search scans the newest nodes: ``"embedded"``
            (one matrix product over their kept embeddings) or ``"exact"`` (records made
            before it replay with it).
    """

    partial: Partial = "adaptive"
    partial_rate: float = 0.05
    nearest_approximation: float = 0.1
    nearest_scan: str = "embedded"

    def __post_init__(self) -> None:
        if self.partial not in PARTIALS:
            raise ValueError(f"partial must be one of {PARTIALS}, got {self.partial!r}")
        if not 0.0 <= self.partial_rate <= 1.0:
            raise ValueError(f"partial_rate must be in [0, 1], got {self.partial_rate}")
        if self.nearest_scan not in SCANS:
            raise ValueError(
                f"nearest_scan must be 'embedded' or 'exact', got {self.nearest_scan!r}"
            )
        if not 0.0 <= self.nearest_approximation < np.inf:
            raise ValueError(
                f"nearest_approximation must be finite and >= 0, got {self.nearest_approximation}"
            )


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
    partial: Partial = "always",
    rate: float = 0.05,
) -> ExtensionRound:
    """Extend ``tree`` toward every row of ``Q_rand`` (nodes added in this round don't serve
    as ``q_near`` of the same round); ``q_goal`` labels new nodes with their distance to it;
    ``partial`` and ``rate`` decide whether blocked extensions add their valid prefix."""
    k = len(Q_rand)
    near, _ = tree.nearest_many(Q_rand)
    paths, joined, _ = steering.toward(tree.nodes[near], Q_rand)
    reached = paths.length <= step
    tried = np.flatnonzero(joined)
    cut = paths.take(tried)
    cut = cut.extract(np.zeros(len(cut)), np.minimum(cut.length, step))
    prefixes = adds_prefixes(tree, partial, rate)
    result = validation.validate(cut, "longest" if prefixes else "none")
    tree.attempts += len(tried)
    tree.advances += int(result.valid.sum())
    full = np.zeros(k, dtype=bool)
    full[tried] = result.valid
    ok = np.zeros(k, dtype=bool)
    ok[tried] = (result.t >= min(validation.resolution, 0.5 * step)) & (prefixes | result.valid)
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
