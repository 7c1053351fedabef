"""Goal-less Interactive-RRT toward a moving target (paper §4.2, Algorithm 3's ``IRRT(q_pv)``).

There is no goal: the user's position is the target. The planner is an
:class:`~.irrt.IRRT` whose query goal is replaced, at every step, by the user's current
configuration (read through its :class:`~hpp_irrt.interaction.UserSource`, or set with
:meth:`TargetIRRT.set_target`):

- labels measure the distance to the target: when the target moves, every node's
  ``goal_distance`` is recomputed (one vectorised call) and the nodes nearest to the new
  target try a direct local path to it (one batched validation);
- samples: RRT's uniform ones, the target itself with probability ``goal_bias``, and the
  user-guided ones of IRRT along ``Fr`` around the target;
- the answer of :meth:`TargetIRRT.plan` is the path to the target once a node reached it,
  else the path to the node nearest to it — *the nearest collision-free position the tree
  can reach* (a target inside an obstacle or behind a wall is never reached).

The tree grows from the character and follows it: :meth:`TargetIRRT.reroot` moves the root
to the character's new position. The part of the tree behind the character is **re-rooted,
not dropped**: the new root is joined to its nearest visible node and the parent links
from that node back to the old root are reversed (straight local paths are symmetric, so
every edge stays valid and nothing is re-checked). Dropping it would throw away the
exploration that makes the planner useful when the target lies behind walls: finding the
way to another room takes a few hundred milliseconds of growth (measured: 0.3–0.5 s for
RRT across the apartment), spread over many iterations of a few milliseconds, and a user
who brings the target back where it was finds the tree there. What keeps the cost of an
iteration constant is the node budget: beyond ``max_nodes`` the oldest nodes are pruned
(keeping the branch to the best node and the ancestors of every node kept), so nearest
neighbour queries and relabelling never grow with the distance walked.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import numpy as np

from ..errors import PlanningError
from ..problem import Query
from ..steering.path import Path
from .extension import Partial
from .irrt import IRRT, IRRTOptions
from .tree import Tree

log = logging.getLogger(__name__)


@dataclass
class TargetIRRTOptions(IRRTOptions):
    """Options of :class:`TargetIRRT` (IRRT's, plus the moving target's).

    Attributes:
        goal_bias: share of samples that are the target itself.
        batch_size: iterations per step (small: a step must fit in an interactive budget).
        try_direct: unused (``plan`` always tries the direct path from the root first).
        max_nodes: node budget; older nodes are pruned beyond it (constant cost).
        neighbours: nodes near a moved target (or a new root) tried for a direct path.
        partial: ``"always"``: extensions stopped by an obstacle add their prefix, so that
            the tree reaches the obstacle around a target inside it (the nearest node is
            walked to).
    """

    goal_bias: float = 0.1
    batch_size: int = 8
    try_direct: bool = False
    max_nodes: int = 2000
    neighbours: int = 8
    partial: Partial = "always"


class TargetIRRT(IRRT):
    """Goal-less IRRT toward the user's moving position (see the module docstring)."""

    name = "target-irrt"
    Options = TargetIRRTOptions
    needs_goal = False

    def __init__(self, problem, options=None, seed: int = 0, user=None, **parts) -> None:
        super().__init__(problem, options, seed, user, **parts)
        if self.steering.n_params:
            raise PlanningError(
                f"{self.name} re-roots its tree by reversing edges: it needs a steering method "
                f"whose local paths are symmetric and parameter-free (straight), not "
                f"{self.steering.kind!r}"
            )
        self._labelled: np.ndarray | None = None

    # -- the target ------------------------------------------------------------------------
    @property
    def target(self) -> np.ndarray | None:
        return self.query.goal

    def set_target(self, q: np.ndarray) -> None:
        """Make ``q`` the target: relabel the nodes and try to join the nearest ones to it."""
        q = self.problem.space.check(q, f"{self.name}: target")
        self.query = Query(self.query.start, q)
        if self.trees:
            self._relabel()

    def _relabel(self) -> None:
        goal = self.query.goal
        if goal is None or (self._labelled is not None and np.array_equal(goal, self._labelled)):
            return
        tree = self.trees[0]
        tree.goal_distance[: tree.n] = tree.distance.from_many(tree.nodes, goal)
        self._labelled = goal.copy()
        self._solution = None
        idx, _ = tree.k_nearest(goal, self.options.neighbours)
        self._solution = self._join_target(tree, idx)

    def _join_target(self, tree: Tree, idx: np.ndarray) -> Path | None:
        """Try the local paths from nodes ``idx`` to the target; the path through the nearest
        valid one (the target becomes a node)."""
        goal = self.query.goal
        if idx.size == 0 or goal is None:
            return None
        reached = idx[tree.goal_distance[idx] <= 0.0]
        if reached.size:
            return self.tree_path(tree, int(reached[0]))
        targets = np.repeat(goal[None], idx.size, 0)
        paths, ok = self.steering.steer(tree.nodes[idx], targets)
        if ok.any():
            ok[ok] = self.validation.validate(paths.take(ok), "none").valid
        if not ok.any():
            return None
        node = tree.add(goal, int(idx[np.argmax(ok)]), self.stats.steps)
        tree.goal_distance[node] = 0.0
        return self.tree_path(tree, node)

    # -- planning --------------------------------------------------------------------------
    def start_solve(self) -> None:
        super().start_solve()
        self._labelled = None

    def _step(self) -> Path | None:
        state = self.guidance.read(self.stats.steps)
        if state is not None and state.connected:
            self.query = Query(self.query.start, np.asarray(state.q, dtype=float))
            self._relabel()
            if self._solution is not None:
                return self._solution
        if self.guidance.state is not None:
            self.guidance.update(self.trees[0])
        result = self.extend_round()
        self.outcomes += np.bincount(result.outcome, minlength=len(self.outcomes))
        self.guidance.publish(self.stats.steps)
        return self.connect_to_goal(self.trees[0], result.added)

    @property
    def best(self) -> int:
        """The node nearest to the target (the root while there is no target)."""
        tree = self.trees[0]
        return int(np.argmin(tree.goal_distance[: tree.n])) if self.target is not None else 0

    @property
    def reached(self) -> bool:
        """Whether a node of the tree is at the target."""
        return self.target is not None and bool(self.trees[0].goal_distance[self.best] <= 0.0)

    def best_path(self) -> Path:
        """The path from the root to the target if reached, else to the node nearest to it."""
        return self.tree_path(self.trees[0], self.best)

    def plan(self, time_budget: float, max_steps: int | None = None) -> Path:
        """Grow the tree toward the target for at most ``time_budget`` s (or ``max_steps``
        steps), stopping once the target is reached; returns :meth:`best_path`."""
        if not self._started:
            self.start_solve()
        self._relabel()
        if self._solution is not None or self.target is None:
            return self.best_path()
        deadline = time.perf_counter() + time_budget
        steps = 0
        while not self.reached and time.perf_counter() < deadline:
            if max_steps is not None and steps >= max_steps:
                break
            self.step()
            steps += 1
        self._prune()
        return self.best_path()

    # -- the tree follows the character ----------------------------------------------------
    def reroot(self, q: np.ndarray) -> bool:
        """Move the root to ``q`` (the character's new position), keeping the tree: ``q`` is
        joined to its nearest visible node and the edges from there to the old root are
        reversed. Returns False when no node is visible from ``q`` (the tree is then dropped
        and a new one starts at ``q``)."""
        q = self.problem.space.check(q, f"{self.name}: new root")
        if not self._started:
            self.query = Query(q, self.query.goal)
            self.start_solve()
            return True
        tree = self.trees[0]
        self.query = Query(q, self.query.goal)
        if np.array_equal(tree.nodes[0], q):
            return True
        idx, dist = tree.k_nearest(q, self.options.neighbours)
        paths, joined = self.steering.steer(np.repeat(q[None], idx.size, 0), tree.nodes[idx])
        valid = np.zeros(idx.size, dtype=bool)
        if joined.any():
            valid[joined] = self.validation.validate(paths.take(joined), "none").valid
        valid |= dist <= 0.0
        if not valid.any():
            log.info("%s: no node visible from the new root: a new tree", self.name)
            self.trees = self._initial_trees()
            self._labelled = None
            self._relabel()
            return False
        anchor = int(idx[np.argmax(valid)])
        self.trees = [self._rerooted(tree, q, anchor, on_node=bool(dist[np.argmax(valid)] <= 0))]
        return True

    def _rerooted(self, tree: Tree, q: np.ndarray, anchor: int, on_node: bool) -> Tree:
        """``tree`` with root ``q`` joined to node ``anchor`` (or ``anchor`` itself if ``q``
        is at it), the chain from ``anchor`` to the old root reversed."""
        n = tree.n
        parents = tree.parents.copy()
        chain = tree.path_to_root(anchor)[::-1]  # anchor, ..., old root
        parents[chain[1:]] = chain[:-1]
        parents[anchor] = -1
        order = np.arange(n)
        if on_node:
            return self._rebuilt(tree, order, parents, root=anchor)
        new = np.concatenate([[q], tree.nodes])
        new_parents = np.concatenate([[-1], np.where(parents >= 0, parents + 1, 0)])
        return self._rebuilt_from(tree, new, new_parents, np.concatenate([[-1], order]))

    def _rebuilt(self, tree: Tree, keep: np.ndarray, parents: np.ndarray, root: int) -> Tree:
        """The nodes ``keep`` of ``tree`` (``parents`` in old indices), ``root`` first."""
        keep = np.concatenate([[root], keep[keep != root]])
        remap = np.full(tree.n, -1, dtype=np.int64)
        remap[keep] = np.arange(keep.size)
        new_parents = np.where(parents[keep] >= 0, remap[np.maximum(parents[keep], 0)], -1)
        new_parents[0] = -1
        return self._rebuilt_from(tree, tree.nodes[keep], new_parents, keep)

    def _rebuilt_from(
        self, tree: Tree, nodes: np.ndarray, parents: np.ndarray, source: np.ndarray
    ) -> Tree:
        """A tree of ``nodes`` with ``parents`` (new indices, root first), labels copied from
        ``tree``'s nodes ``source`` (``-1``: a new node)."""
        new = Tree(
            self.problem.space,
            nodes[0],
            tree.distance,
            0,
            capacity=max(1024, len(nodes)),
            approximation=tree.approximation,
            scan=tree.scan,
        )
        if len(nodes) > 1:
            new.add_many(nodes[1:], parents[1:])
        old = source >= 0
        for name in ("collisions", "extensions", "iteration"):
            getattr(new, name)[: new.n][old] = getattr(tree, name)[source[old]]
        goal = self.query.goal
        if goal is not None:
            new.goal_distance[: new.n] = new.distance.from_many(new.nodes, goal)
        return new

    def _prune(self) -> None:
        """Keep at most ``max_nodes`` nodes: the branch to the best node, the newest nodes,
        and the ancestors of every node kept."""
        tree = self.trees[0]
        limit = self.options.max_nodes
        if tree.n <= limit:
            return
        keep = np.zeros(tree.n, dtype=bool)
        keep[tree.path_to_root(self.best)] = True
        keep[tree.n - limit // 2 :] = True
        parents = tree.parents
        while True:
            up = parents[keep]
            up = up[up >= 0]
            grown = keep.copy()
            grown[up] = True
            if grown.sum() == keep.sum():
                break
            keep = grown
        self.trees = [self._rebuilt(tree, np.flatnonzero(keep), parents, root=0)]
        log.debug("%s: pruned the tree from %d to %d nodes", self.name, tree.n, self.trees[0].n)
