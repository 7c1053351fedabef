"""Bidirectional Interactive-RRT (beyond the paper): RRT-Connect's two trees, the user guiding
the tree nearer to them.

Each ``step()`` is an RRT-Connect round (:mod:`.rrt_connect`): the active tree extends toward
``batch_size`` samples, the other tree greedily connects toward the new nodes, the trees
swap. The user's guidance (:mod:`.guidance`) follows Algorithm 1 on the *guided tree* — the
tree whose nearest node is nearer to ``q_user`` under the planner's distance: ``L_near``,
labels, ``Fa``/``Fu``/``Fr`` come from it, and when it is the active tree a share of its
samples is drawn along ``Fr`` around ``q_user``.

Why the nearer tree: a user who starts at the start leads the start tree out of it, as in
the paper; a user who knows the goal's neighbourhood (the last centimetres into a slot, the
way out of the goal's room) leads the goal tree there — the part a single tree grown from
the start finds hardest. Labels measure the distance to the other end of the query (goal
for the start tree, start for the goal tree), so ``Fa`` points toward progress in both.

With no user, or an idle one, no sample is replaced and the generator draws exactly
RRT-Connect's numbers: same seed, same trees as :class:`~.rrt_connect.RRTConnect`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..forces import ForceOptions
from ..sampling import SamplingOptions
from ..steering.path import Path
from .extension import Extension, extend
from .guidance import GuidedPlanner
from .rrt_connect import RRTConnect, RRTConnectOptions
from .tree import Tree


@dataclass
class BiIRRTOptions(RRTConnectOptions):
    """Options of :class:`BiIRRT` (RRT-Connect's, plus the pseudo-forces and the sampler).

    ``grown_nodes`` is off: a guided session's rounds keep their size and connections (the
    larger rounds of grown trees were measured on automatic RRT-Connect only).
    """

    grown_nodes: int | None = None
    forces: ForceOptions = field(default_factory=ForceOptions)
    sampling: SamplingOptions = field(default_factory=SamplingOptions)


class BiIRRT(GuidedPlanner, RRTConnect):
    """RRT-Connect guided by a :class:`~hpp_irrt.interaction.UserSource` (``user=``; module
    docstring).

    Attributes:
        guidance: the user's guidance: events, forces.
        guided: index of the tree the user guides at the current step (0 start, 1 goal).
        outcomes: how many extensions ended in each :class:`Extension` class.
    """

    name = "birrt"
    Options = BiIRRTOptions
    guided: int = 0

    def start_solve(self) -> None:
        super().start_solve()
        self.guided = 0

    def _initial_trees(self) -> list[Tree]:
        trees = super()._initial_trees()
        trees[0].goal_distance[0] = self.distance(self.query.start, self.query.goal)
        trees[1].goal_distance[0] = trees[0].goal_distance[0]
        return trees

    def _target(self, i: int) -> np.ndarray:
        """The other end of the query: what tree ``i``'s labels measure the distance to."""
        return self.query.goal if i == 0 else self.query.start

    def _extend(self, i: int, samples: np.ndarray) -> np.ndarray:
        if i == self.guided:
            samples = self.guidance.guide(samples, self.trees[i], self.rng)
        result = extend(
            self.trees[i],
            self.tree_steering(i),
            self.validation,
            samples,
            self.extend_step,
            self.stats.steps,
            self._target(i),
            self.options.partial,
            self.options.partial_rate,
        )
        self.outcomes += np.bincount(result.outcome, minlength=len(Extension))
        return result.added

    def _step(self) -> Path | None:
        state = self.guidance.read(self.stats.steps)
        if state is not None:
            near = [tree.nearest(state.q)[1] for tree in self.trees]
            self.guided = int(np.argmin(near))
            self.guidance.update(self.trees[self.guided])
        found = super()._step()
        self.guidance.publish(self.stats.steps)
        return found
