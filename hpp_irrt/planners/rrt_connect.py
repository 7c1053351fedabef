"""RRT-Connect (Kuffner & LaValle 2000): two trees, one from the start and one from the goal.

Each ``step()`` is a round: ``batch_size`` samples extend the active tree by ε (batched,
as in :mod:`.rrt`); then the other tree greedily *connects* toward every new node (or the
``connect_targets`` nearest to it) — the whole local path from its nearest node is
validated (in chunks, so an edge stops at its first collision) and nodes are added every ε
along the longest valid prefix. A local path validated to its end joins the trees. The
trees then swap roles. Once both trees are grown (``grown_nodes``, 512 by default), rounds
take 64 samples and connect toward the 8 new nodes nearest to the other tree: the connections
of a grown tree's round mostly run along each other and stop at the same obstacles.

The goal tree steers reversed local paths (``SteeringMethod.reversed``) and ranks its
nodes by ``d(q → node)``: its edges, read from the goal back to the start, run forward —
with a forward-favouring steering method the solution walks forward all along.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..steering.base import SteeringMethod
from ..steering.local_path import LocalPaths
from ..steering.path import Path
from .base import Planner
from .extension import GrowthOptions, extend
from .tree import Tree


@dataclass
class RRTConnectOptions(GrowthOptions):
    """Options of :class:`RRTConnect` (with :class:`~.extension.GrowthOptions`).

    Attributes:
        extend_step: ε, the longest extension (metric units); ``None``: the problem's.
        batch_size: samples per ``step()``.
        try_direct: whether the first step tries the direct local path to the goal.
        connect_targets: the other tree connects toward this many of a round's new nodes,
            those nearest to it (0: all of them, the default). Fewer connections waste less
            where the trees' connections of one round run along each other, but lose the
            directions that find narrow passages. Campaign of 10 seeds (median time, 4
            against all): crate 2.6 s against 4.6, doors 0.90 against 1.23, apartment 0.25
            against 0.36, but hole 0.30 1.39 s against 0.039, silencer 19.7 s (50 %
            solved) against 9.8 (70 %), puzzle_mesh 7.8 against 5.9.
        grown_nodes: once both trees have this many nodes, rounds take ``grown_batch_size``
            samples and connect toward ``grown_connect_targets`` new nodes instead (``None``:
            never). Small trees need every connection (a new node by a narrow
            passage connects through it); grown trees' connections mostly run along each
            other and stop at the same obstacles. 10 seeds, the rounds before it against
            ``grown_nodes=512``, 64 samples, 8 targets (median time): doors 0.57 s against
            0.48, crate 3.03 against 1.92, puzzle_mesh 3.6 (7/10 solved) against 2.0 (9/10),
            slot 3/10 against 5/10 solved, hole 0.30 0.083 s either way (9/10 against 10/10),
            hole 0.26 3/10 against 2/10 solved (``benchmarks/results/speed_targets.md``).
        grown_batch_size: samples per round of grown trees.
        grown_connect_targets: ``connect_targets`` of grown trees' rounds.
    """

    extend_step: float | None = None
    batch_size: int = 32
    try_direct: bool = True
    connect_targets: int = 0
    grown_nodes: int | None = 512
    grown_batch_size: int = 64
    grown_connect_targets: int = 8

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.grown_nodes is not None and self.grown_nodes < 1:
            raise ValueError(f"grown_nodes must be None or >= 1, got {self.grown_nodes}")
        if self.batch_size < 1 or self.grown_batch_size < 1:
            raise ValueError(
                f"batch_size and grown_batch_size must be >= 1, got {self.batch_size}, "
                f"{self.grown_batch_size}"
            )
        if self.connect_targets < 0 or self.grown_connect_targets < 0:
            raise ValueError(
                "connect_targets and grown_connect_targets must be >= 0 (0: all), got "
                f"{self.connect_targets}, {self.grown_connect_targets}"
            )


class RRTConnect(Planner):
    """Bidirectional RRT with greedy connection."""

    name = "rrtconnect"
    Options = RRTConnectOptions

    def __init__(self, problem, options: RRTConnectOptions | None = None, seed: int = 0, **parts):
        super().__init__(problem, options, seed, **parts)
        self._active = 0

    def _initial_trees(self) -> list[Tree]:
        self._active = 0
        return [self.new_tree(self.query.start), self.new_tree(self.query.goal, from_goal=True)]

    def tree_steering(self, i: int) -> SteeringMethod:
        """Steering of tree ``i`` (0: from the start, 1: from the goal, reversed)."""
        return self.steering if i == 0 else self.steering.reversed()

    def _step(self) -> Path | None:
        a, b = self._active, 1 - self._active
        self._active = b
        tree_a, tree_b = self.trees[a], self.trees[b]
        n, targets = self._round_sizes()
        self.stats.iterations += n
        new = self._extend(a, self.problem.space.sample(self.rng, n))
        if new.size == 0:
            return None
        near, gap = tree_b.nearest_many(tree_a.nodes[new])
        if targets and new.size > targets:
            # the new nodes nearest to tree b, in their order: the others' connections would
            # start from the same state of tree b, mostly along each other
            keep = np.sort(np.argsort(gap, kind="stable")[:targets])
            new, near = new[keep], near[keep]
        Q_new = tree_a.nodes[new]
        steering_b = self.tree_steering(b)
        if steering_b.free_headings:  # joins exact; growth toward the new nodes' positions
            joined = self._join_exact(a, tree_a, new, tree_b, near)
            if joined is not None:
                return joined
        paths, joinable, exact = steering_b.toward(tree_b.nodes[near], Q_new)
        tried = np.flatnonzero(joinable)
        paths, near_tried, new_tried = paths.take(tried), near[tried], new[tried]
        result = self.validation.validate(paths)
        joined = np.flatnonzero(result.valid & exact[tried])
        if joined.size:
            return self._joined(a, tree_a, tree_b, paths, near_tried, new_tried, int(joined[0]))
        self._grow_along(tree_b, near_tried, paths, result.t)
        return None

    def _round_sizes(self) -> tuple[int, int]:
        """Samples and connection targets of this round (``grown_nodes``: larger rounds,
        fewer connections, once both trees are grown)."""
        opt = self.options
        if opt.grown_nodes is not None and min(len(t) for t in self.trees) >= opt.grown_nodes:
            return opt.grown_batch_size, opt.grown_connect_targets
        return opt.batch_size, opt.connect_targets

    def _extend(self, i: int, samples: np.ndarray) -> np.ndarray:
        """Extend tree ``i`` toward ``samples``; the indices of the nodes added."""
        return extend(
            self.trees[i],
            self.tree_steering(i),
            self.validation,
            samples,
            self.extend_step,
            self.stats.steps,
            partial=self.options.partial,
            rate=self.options.partial_rate,
        ).added

    def _join_exact(self, a, tree_a, new, tree_b, near) -> Path | None:
        """Exact local paths from tree b's nearest nodes to tree a's new nodes, if valid."""
        paths, ok = self.tree_steering(1 - a).steer(tree_b.nodes[near], tree_a.nodes[new])
        tried = np.flatnonzero(ok)
        if tried.size == 0:
            return None
        paths = paths.take(tried)
        valid = np.flatnonzero(self.validation.validate(paths, "none").valid)
        if valid.size == 0:
            return None
        return self._joined(a, tree_a, tree_b, paths, near[tried], new[tried], int(valid[0]))

    def _joined(self, a, tree_a, tree_b, paths, near, new, k: int) -> Path:
        link = paths.take(np.array([k]))
        if a == 0:  # tree b grows from the goal: its link runs goal-wards reversed
            return self.join(tree_a, int(new[k]), link.reversed(), tree_b, int(near[k]))
        return self.join(tree_b, int(near[k]), link, tree_a, int(new[k]))

    def _grow_along(
        self, tree: Tree, near: np.ndarray, paths: LocalPaths, valid_length: np.ndarray
    ) -> None:
        """Add nodes every ε along the valid prefix of each local path (greedy connect)."""
        eps = self.extend_step
        min_progress = min(self.validation.resolution, 0.5 * eps)
        edges, s0, s1 = [], [], []
        for k in np.flatnonzero(valid_length >= min_progress):
            s = np.arange(eps, valid_length[k], eps)
            if valid_length[k] - (s[-1] if s.size else 0.0) >= min_progress:
                s = np.append(s, valid_length[k])
            if s.size:
                edges.append(np.full(s.size, k))
                s1.append(s)
                s0.append(np.concatenate([[0.0], s[:-1]]))
        if not edges:
            return
        edge, s0, s1 = np.concatenate(edges), np.concatenate(s0), np.concatenate(s1)
        points = paths.eval(edge, s1)
        params = None
        if self.steering.n_params:
            params = paths.take(edge).extract(s0, s1).params
        first = np.r_[True, edge[1:] != edge[:-1]]
        base = len(tree)
        parents = base + np.arange(edge.size) - 1
        parents[first] = near[edge[first]]
        tree.add_many(points, parents, self.stats.steps, params)
