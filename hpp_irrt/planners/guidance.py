"""The user's guidance of a tree (paper §3.2): read the user, pseudo-forces, guided samples.

One :class:`UserGuidance` serves the Interactive-RRT (:mod:`.irrt`, one tree) and the
bidirectional IRRT (:mod:`.birrt`, the tree nearer to the user):

1. ``read(step)``: the user's state for this planner step, logged with the step number
   (replaying the log reproduces the tree);
2. ``update(tree)``: ``L_near ←`` the ``p`` nodes of ``tree`` nearest to ``q_user`` (under the
   tree's distance), their label-weighted centre of mass, ``Fa``, ``Fu``, ``Fr``
   (:mod:`hpp_irrt.forces`);
3. ``guide(Q, tree, rng)``: a share ``(1 − β)·activity·min(1, ℓ/σ⊥)`` of the samples ``Q``
   replaced by samples along ``Fr`` around ``q_user`` (:mod:`hpp_irrt.sampling`), ``ℓ`` the
   distance from their mean to ``tree`` — faded where the tree already covers what the user
   suggests. With no user, or an idle one, ``Q`` is left as is and the generator is not
   touched: the planner is then exactly its plain counterpart (same seed, same tree);
4. ``publish(step)``: the forces back to the user (device force, viewer arrows).
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigurationError
from ..forces import ForceOptions, Forces, compute_forces
from ..interaction import Feedback, InteractionEvent, UserSource, UserState
from ..sampling import SamplingOptions, guided_samples
from ..spaces.configuration_space import ConfigurationSpace
from .extension import Extension
from .tree import Tree


class UserGuidance:
    """A user's guidance of a planner's tree (see the module docstring).

    Attributes:
        events: every user state consumed, with its step.
        forces: the pseudo-forces of the last update (``None`` before the first user state).
        state: the user's state of the current step.
    """

    def __init__(
        self,
        space: ConfigurationSpace,
        user: UserSource | None,
        forces: ForceOptions,
        sampling: SamplingOptions,
        who: str,
    ) -> None:
        self.space, self.user = space, user
        self.force_options, self.sampling = forces, sampling
        self.who = who
        self.reset()

    def reset(self) -> None:
        self.events: list[InteractionEvent] = []
        self.forces: Forces | None = None
        self.state: UserState | None = None

    def read(self, step: int) -> UserState | None:
        """The user's state at ``step`` (``None``: no user); checks its size."""
        self.state = None
        if self.user is None:
            return None
        state = self.user.user_state(step)
        if state is None:
            return None
        q = np.asarray(state.q, dtype=float)
        if q.shape != (self.space.nq,):
            raise ConfigurationError(
                f"{self.who}: the user's configuration has {q.size} values, the problem's "
                f"configuration space has {self.space.nq}"
            )
        self.events.append(InteractionEvent(step, state))
        self.state = state
        return state

    @property
    def active(self) -> bool:
        state = self.state
        return state is not None and state.connected and state.activity > 0.0

    def update(self, tree: Tree) -> None:
        """``Fa``, ``Fu``, ``Fr`` from the nodes of ``tree`` nearest to the user."""
        state = self.state
        if state is None:
            return
        idx, _ = tree.k_nearest(state.q, self.force_options.neighbours)
        self.forces = compute_forces(
            self.space,
            np.asarray(state.q, dtype=float),
            np.asarray(state.q_before, dtype=float),
            tree.nodes[idx],
            tree.collisions[idx],
            tree.goal_distance[idx],
            self.force_options,
        )

    def share(self, tree: Tree) -> float:
        """Share of guided samples: ``(1 − β)·activity·min(1, ℓ / σ⊥)``, ``ℓ`` the distance
        from the guided samples' mean ``q_user ⊕ λ·Fr`` to ``tree``."""
        state, options = self.state, self.sampling
        share = (1.0 - options.uniform_fraction) * min(state.activity, 1.0)
        if share <= 0.0 or self.forces is None:
            return share
        mean = self.space.integrate(state.q, options.gain * self.forces.fr)
        _, lead = tree.nearest(mean)
        return share * min(1.0, lead / options.sigma)

    def guide(self, Q: np.ndarray, tree: Tree, rng: np.random.Generator) -> np.ndarray:
        """``Q`` with a share of its samples replaced by guided ones (in place)."""
        if not self.active:
            return Q
        guided = rng.random(len(Q)) < self.share(tree)
        if guided.any():
            fr = self.forces.fr if self.forces is not None else np.zeros(self.space.nv)
            Q[guided] = guided_samples(
                self.space, rng, self.state.q, fr, int(guided.sum()), self.sampling
            )
        return Q

    def publish(self, step: int) -> None:
        """Send this step's forces back to the user."""
        if self.forces is None or self.state is None or self.user is None:
            return
        f = self.forces
        self.user.publish(Feedback(step, f.q_user, f.com, f.fa, f.fu, f.fr))


class GuidedPlanner:
    """What the guided planners (:class:`~.irrt.IRRT`, :class:`~.birrt.BiIRRT`) add to their
    plain counterpart, mixed in before it: the user, their :class:`UserGuidance`, and the
    count of extension outcomes.

    Attributes:
        guidance: the user's guidance: events, forces.
        outcomes: how many extensions ended in each :class:`~.extension.Extension` class.
    """

    def __init__(
        self, problem, options=None, seed: int = 0, user: UserSource | None = None, **parts
    ) -> None:
        super().__init__(problem, options, seed, **parts)
        self.user = user
        self.guidance = UserGuidance(
            problem.space, user, self.options.forces, self.options.sampling, self.name
        )
        self.outcomes = np.zeros(len(Extension), dtype=np.int64)

    @property
    def events(self) -> list[InteractionEvent]:
        """Every user state consumed, with its step (replaying them reproduces the tree)."""
        return self.guidance.events

    @property
    def forces(self) -> Forces | None:
        """The pseudo-forces of the last step (``None`` before the first user state)."""
        return self.guidance.forces

    def start_solve(self) -> None:
        super().start_solve()
        self.guidance.reset()
        self.outcomes[:] = 0
