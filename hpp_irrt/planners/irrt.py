"""Interactive-RRT (paper §3.2, Algorithm 1): an RRT whose sampling follows the user.

Each ``step()`` is a round of ``batch_size`` iterations of Algorithm 1:

1. read the user's state (``UserSource.user_state``) and log it with the step number;
2. ``q_rand ← SAMPLE(Fa, Fu)``: guided samples along ``Fr`` around ``q_user`` with
   probability ``(1 − β)·activity``, faded where the tree already covers what the user
   suggests (:meth:`IRRT.guided_share`), RRT's uniform (goal-biased) samples otherwise
   (:mod:`hpp_irrt.sampling`);
3. ``q_near ← NEAREST(q_rand)`` and ``CONNECT``: the batched classical extension by ε,
   classified Collision / Obstacle / Advanced / Reached, labels updated
   (:mod:`.extension`);
4. ``L_near ←`` the ``p`` nodes nearest to ``q_user``; ``COM``, ``Fa``, ``Fu``, ``Fr``
   (:mod:`hpp_irrt.forces`), published back to the user (device force, viewer arrow).

(The forces are computed at the start of the round, from the tree as it stands and the
freshest user state, and steer that round's samples; the paper computes them at the end
of an iteration for the next one — the same thing, shifted by half a round.)

With no user, or a user whose activity is 0 (idle), IRRT draws exactly RRT's samples from
the same generator: same seed, same tree as :class:`~.rrt.RRT`.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from ..forces import ForceOptions
from ..sampling import SamplingOptions
from ..steering.path import Path
from .extension import Extension
from .guidance import GuidedPlanner
from .rrt import RRT, RRTOptions

log = logging.getLogger(__name__)


@dataclass
class IRRTOptions(RRTOptions):
    """Options of :class:`IRRT` (RRT's, plus the pseudo-forces and the guided sampler)."""

    forces: ForceOptions = field(default_factory=ForceOptions)
    sampling: SamplingOptions = field(default_factory=SamplingOptions)


class IRRT(GuidedPlanner, RRT):
    """Interactive RRT guided by a :class:`~hpp_irrt.interaction.UserSource` (``user=``).

    Attributes:
        guidance: the user's guidance (:mod:`.guidance`): events, forces.
        outcomes: how many extensions ended in each :class:`Extension` class.
    """

    name = "irrt"
    Options = IRRTOptions

    def sample(self, n: int) -> np.ndarray:
        """RRT's samples, a share of them replaced by guided ones (:mod:`.guidance`)."""
        return self.guidance.guide(super().sample(n), self.trees[0], self.rng)

    def _step(self) -> Path | None:
        if self.guidance.read(self.stats.steps) is not None:
            self.guidance.update(self.trees[0])
        result = self.extend_round()
        self.outcomes += np.bincount(result.outcome, minlength=len(Extension))
        self.guidance.publish(self.stats.steps)
        return self.connect_to_goal(self.trees[0], result.added)
