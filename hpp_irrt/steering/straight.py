"""Steering methods: the local path between two configurations (HPP's ``SteeringMethod``).

:class:`StraightSteering` joins configurations by the geodesic of the configuration space
(a straight translation with a rotation about a fixed axis, see
:mod:`hpp_irrt.spaces.configuration_space`). ``extend`` cuts it at the RRT step ε — the
"classical extension" of the paper. The locomotion planners add a curvature-bounded
Bézier steering method for the character's bounding box.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from ..spaces.configuration_space import ConfigurationSpace


class SteeringMethod(ABC):
    """Computes local paths; planners use ``extend`` to cut them at a length."""

    def __init__(self, space: ConfigurationSpace) -> None:
        self.space = space

    @abstractmethod
    def extend(
        self, Q_from: np.ndarray, Q_to: np.ndarray, max_length: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """Targets at most ``max_length`` along the local path from each ``Q_from`` to ``Q_to``.

        Returns ``(Q_target, reached)``: the targets (K, nq) and whether each is ``Q_to``.
        """


class StraightSteering(SteeringMethod):
    """Geodesic local paths."""

    def extend(self, Q_from, Q_to, max_length):
        V = self.space.differences(Q_from, Q_to)
        length = self.space.weighted_norms(V)
        reached = length <= max_length
        scale = np.where(reached, 1.0, max_length / np.maximum(length, 1e-300))
        targets = self.space.integrates(Q_from, scale[:, None] * V)
        targets[reached] = np.atleast_2d(Q_to)[reached]
        return targets, reached
