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

from ..errors import ConfigurationError
from ..forces import ForceOptions, Forces, compute_forces
from ..interaction import Feedback, InteractionEvent, UserSource, UserState
from ..sampling import SamplingOptions, guided_samples
from ..steering.path import Path
from .extension import Extension
from .rrt import RRT, RRTOptions

log = logging.getLogger(__name__)


@dataclass
class IRRTOptions(RRTOptions):
    """Options of :class:`IRRT` (RRT's, plus the pseudo-forces and the guided sampler)."""

    forces: ForceOptions = field(default_factory=ForceOptions)
    sampling: SamplingOptions = field(default_factory=SamplingOptions)


class IRRT(RRT):
    """Interactive RRT guided by a :class:`~hpp_irrt.interaction.UserSource`.

    Attributes:
        events: every user state consumed, with its step (replaying them reproduces the tree).
        forces: the pseudo-forces of the last step (``None`` before the first user state).
        outcomes: how many extensions ended in each :class:`Extension` class.
    """

    name = "irrt"
    Options = IRRTOptions

    def __init__(
        self,
        problem,
        options: IRRTOptions | None = None,
        seed: int = 0,
        user: UserSource | None = None,
        **parts,
    ) -> None:
        super().__init__(problem, options, seed, **parts)
        self.user = user
        self.events: list[InteractionEvent] = []
        self.forces: Forces | None = None
        self.outcomes = np.zeros(len(Extension), dtype=np.int64)
        self._state: UserState | None = None

    def start_solve(self) -> None:
        super().start_solve()
        self.events = []
        self.forces = None
        self.outcomes[:] = 0
        self._state = None

    def _read_user(self) -> UserState | None:
        if self.user is None:
            return None
        state = self.user.user_state(self.stats.steps)
        if state is None:
            return None
        q = np.asarray(state.q, dtype=float)
        if q.shape != (self.problem.space.nq,):
            raise ConfigurationError(
                f"{self.name}: the user's configuration has {q.size} values, the problem's "
                f"configuration space has {self.problem.space.nq}"
            )
        self.events.append(InteractionEvent(self.stats.steps, state))
        return state

    def guided_share(self, state: UserState) -> float:
        """Share of guided samples: ``(1 − β)·activity·min(1, ℓ / σ⊥)``.

        ``ℓ`` is the distance from the guided samples' mean ``q_user ⊕ λ·Fr`` to the tree:
        where the tree has already reached what the user suggests (``ℓ → 0``), guided
        samples would only thicken it, so the planner explores like RRT instead; as soon as
        the user leads again (or passes through an obstacle the tree cannot reach), the
        guidance is back in full.
        """
        options = self.options.sampling
        share = (1.0 - options.uniform_fraction) * min(state.activity, 1.0)
        if share <= 0.0 or self.forces is None:
            return share
        mean = self.problem.space.integrate(state.q, options.gain * self.forces.fr)
        _, lead = self.trees[0].nearest(mean)
        return share * min(1.0, lead / options.sigma)

    def sample(self, n: int) -> np.ndarray:
        """RRT's samples, a share of them (:meth:`guided_share`) replaced by guided ones."""
        state = self._state
        if state is None or not state.connected or state.activity <= 0.0:
            return super().sample(n)
        Q = super().sample(n)
        guided = self.rng.random(n) < self.guided_share(state)
        if guided.any():
            fr = self.forces.fr if self.forces is not None else np.zeros(self.problem.space.nv)
            Q[guided] = guided_samples(
                self.problem.space, self.rng, state.q, fr, int(guided.sum()), self.options.sampling
            )
        return Q

    def _step(self) -> Path | None:
        self._state = self._read_user()
        if self._state is not None:
            self.forces = self._forces(self._state)
        result = self.extend_round()
        self.outcomes += np.bincount(result.outcome, minlength=len(Extension))
        if self.forces is not None and self._state is not None and self.user is not None:
            f = self.forces
            self.user.publish(Feedback(self.stats.steps, f.q_user, f.com, f.fa, f.fu, f.fr))
        return self.connect_to_goal(self.trees[0], result.added)

    def _forces(self, state: UserState) -> Forces:
        tree = self.trees[0]
        idx, _ = tree.k_nearest(state.q, self.options.forces.neighbours)
        return compute_forces(
            self.problem.space,
            np.asarray(state.q, dtype=float),
            np.asarray(state.q_before, dtype=float),
            tree.nodes[idx],
            tree.collisions[idx],
            tree.goal_distance[idx],
            self.options.forces,
        )
