"""Pseudo-forces exchanged by the user and the Interactive-RRT (paper §3.2.1–3.2.3).

All forces are tangent vectors of the configuration space at the user's configuration
``q_user`` (``nv`` values: metres for translations, radians for rotations — see
:mod:`hpp_irrt.spaces.configuration_space`), so that they are right on SE(3) and SE(2).

Algorithm force ``Fa`` (§3.2.1)
    The label-weighted centre of mass of the ``p`` tree nodes nearest to ``q_user``,
    computed in the tangent space at ``q_user``::

        COM = q_user ⊕ Σ wᵢ (qᵢ ⊖ q_user) / Σ wᵢ,      Fa = COM ⊖ q_user

    with weights ``wᵢ = 1 / ((1 + cᵢ)·(ε_d + dᵢ))`` (:func:`label_weights`): ``cᵢ`` the
    collisions met when extending node i, ``dᵢ`` its distance to the goal, ``ε_d`` keeping
    weights finite at the goal (problem units: :meth:`ForceOptions.at_scale` makes it
    :data:`GOAL_EPSILON` × the problem's interaction scale, so that the weights of a problem
    ×100 are those of the original /100 and ``Fa`` is the same in normalised units). Nodes
    that are close to the goal and free to grow pull hardest. Without a goal, ``dᵢ = 0``.

User force ``Fu`` (§3.2.2)
    The user's motion: ``Fu = q_user ⊖ q_before``, the tangent displacement from the user's
    configuration ``horizon`` seconds earlier (taken from the device history). Measuring it
    over a fixed time rather than since the previous planner step keeps it independent of
    the planner's rate, which the paper requires to be unrelated to the device's. The horizon is
    a time (the device loop's ``horizon``), the same whatever the problem's units.

Resulting force (§3.2.3)
    ``Fr = α·Fu + (1 − α)·Fa`` (α = 0.5 in the paper).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from .spaces.configuration_space import ConfigurationSpace

#: Default ``ε_d`` relative to the problem's interaction scale (:mod:`hpp_irrt.scale`).
GOAL_EPSILON = 0.05


@dataclass(frozen=True)
class ForceOptions:
    """Constants of the pseudo-forces.

    Attributes:
        alpha: share of the user in ``Fr = α·Fu + (1 − α)·Fa`` (paper: 0.5).
        neighbours: ``p``, tree nodes around ``q_user`` whose centre of mass gives ``Fa``
            (paper: 10).
        goal_epsilon: ``ε_d`` of the label weights, problem units (0.05: a metre-sized
            problem's; :meth:`at_scale` scales it to the problem).
    """

    alpha: float = 0.5
    neighbours: int = 10
    goal_epsilon: float = GOAL_EPSILON

    def __post_init__(self) -> None:
        if not 0.0 <= self.alpha <= 1.0:
            raise ValueError(f"alpha must be in [0, 1], got {self.alpha}")
        if self.neighbours < 1:
            raise ValueError(f"neighbours (p) must be >= 1, got {self.neighbours}")
        if not (np.isfinite(self.goal_epsilon) and self.goal_epsilon > 0):
            raise ValueError(f"goal_epsilon must be > 0, got {self.goal_epsilon}")

    @classmethod
    def at_scale(cls, scale: float, **options: Any) -> ForceOptions:
        """Options for a problem of interaction scale ``scale``: ``ε_d =``
        :data:`GOAL_EPSILON` × ``scale`` unless ``options`` give it (absolute)."""
        if not (np.isfinite(scale) and scale > 0):
            raise ValueError(f"the problem's scale must be > 0, got {scale}")
        epsilon = options.get("goal_epsilon", GOAL_EPSILON * scale)
        return replace(cls(**options), goal_epsilon=epsilon)


@dataclass
class Forces:
    """The pseudo-forces of one planner step, all tangent at ``q_user``."""

    q_user: np.ndarray
    com: np.ndarray  # centre of mass of the labelled neighbours (configuration)
    fa: np.ndarray
    fu: np.ndarray
    fr: np.ndarray


def label_weights(
    collisions: np.ndarray, goal_distance: np.ndarray, goal_epsilon: float
) -> np.ndarray:
    """``wᵢ = 1 / ((1 + cᵢ)·(ε_d + dᵢ))``; infinite distances (no goal) count as 0."""
    d = np.where(np.isfinite(goal_distance), goal_distance, 0.0)
    return 1.0 / ((1.0 + np.asarray(collisions, dtype=float)) * (goal_epsilon + d))


def centre_of_mass(
    space: ConfigurationSpace, q_user: np.ndarray, Q: np.ndarray, weights: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Weighted centre of mass of configurations ``Q`` in the tangent space at ``q_user``.

    Returns ``(com, v)`` with ``v = com ⊖ q_user``.
    """
    V = space.differences(np.repeat(q_user[None, :], len(Q), 0), Q)
    v = (weights[:, None] * V).sum(0) / weights.sum()
    return space.integrate(q_user, v), v


def compute_forces(
    space: ConfigurationSpace,
    q_user: np.ndarray,
    q_before: np.ndarray,
    neighbours: np.ndarray,
    collisions: np.ndarray,
    goal_distance: np.ndarray,
    options: ForceOptions,
) -> Forces:
    """``Fa``, ``Fu`` and ``Fr`` from the user's configurations and the labelled neighbours."""
    weights = label_weights(collisions, goal_distance, options.goal_epsilon)
    com, fa = centre_of_mass(space, q_user, neighbours, weights)
    fu = space.difference(q_before, q_user)
    fr = options.alpha * fu + (1.0 - options.alpha) * fa
    return Forces(q_user.copy(), com, fa, fu, fr)
