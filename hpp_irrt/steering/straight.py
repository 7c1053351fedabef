"""Straight local paths: geodesics of the configuration space, and the steering method
making them (HPP's ``Straight``; the paper's local method of §3 and of the 2-DoF planner).

A straight local path from ``q0`` to ``q1`` is ``q(t) = q0 ⊕ (t/L)·(q1 ⊖ q0)`` on the space's
steering group (R³ × SO(3) for a free flyer: the origin moves along a segment while the
body turns about a fixed axis; R² × SO(2) for a planar root — *not* Pinocchio's SE(3) /
SE(2) screw motion, see :mod:`hpp_irrt.spaces.configuration_space`). Its parameter is the
natural metric's arc length: ``L = ‖W·(q1 ⊖ q0)‖`` (m), and the speed of every robot point
per unit of ``t`` is at most the space's constant ``κ`` (:mod:`.point_speed`). Any piece of a
straight path is the straight path between its ends, so trees store no parameters for it.
"""

from __future__ import annotations

import numpy as np

from ..spaces.configuration_space import ConfigurationSpace
from .base import SteeringMethod
from .local_path import LocalPaths


class StraightPaths(LocalPaths):
    """Geodesic local paths (see the module docstring).

    Args:
        space: the configuration space.
        Q0, Q1: end configurations, shape (K, nq).
        V: ``Q1 ⊖ Q0`` if already known (saves a Pinocchio call).
        length: ``‖W·V‖`` if already known (the lengths of the paths ``V`` was taken from).

    Robot points move at most ``space.point_speed`` (``κ``) per metre of path.
    """

    kind = "straight"

    def __init__(
        self,
        space: ConfigurationSpace,
        Q0: np.ndarray,
        Q1: np.ndarray,
        V: np.ndarray | None = None,
        length: np.ndarray | None = None,
    ) -> None:
        Q0, Q1 = np.atleast_2d(Q0), np.atleast_2d(Q1)
        self.V = space.differences(Q0, Q1) if V is None else np.atleast_2d(V)
        super().__init__(space, Q0, Q1, space.weighted_norms(self.V) if length is None else length)

    def eval(self, edge, t):
        edge = np.asarray(edge, dtype=np.int64)
        u = self._fraction(edge, t)
        return self.space.integrates(self.Q0[edge], u[:, None] * self.V[edge])

    def derivative(self, edge, t):
        edge = np.asarray(edge, dtype=np.int64)
        length = self.length[edge]
        scale = np.where(length > 0, 1.0 / np.where(length > 0, length, 1.0), 0.0)
        return self.V[edge] * scale[:, None]

    def speed_bound(self):
        return np.full(len(self), self.space.point_speed)

    def extract(self, t0, t1):
        k = np.arange(len(self))
        u0 = self._fraction(k, np.broadcast_to(t0, k.shape))
        u1 = self._fraction(k, np.broadcast_to(t1, k.shape))
        Q0 = self.space.integrates(self.Q0, u0[:, None] * self.V)
        Q1 = self.space.integrates(self.Q0, u1[:, None] * self.V)
        return StraightPaths(self.space, Q0, Q1, (u1 - u0)[:, None] * self.V)

    def take(self, idx):
        return StraightPaths(self.space, self.Q0[idx], self.Q1[idx], self.V[idx], self.length[idx])

    def reversed(self):  # exact on R^n x SO(n)
        return StraightPaths(self.space, self.Q1, self.Q0, -self.V, self.length)

    @classmethod
    def concatenate(cls, parts):
        first = parts[0]
        return StraightPaths(
            first.space,
            np.concatenate([p.Q0 for p in parts]),
            np.concatenate([p.Q1 for p in parts]),
            np.concatenate([p.V for p in parts]),
            np.concatenate([p.length for p in parts]),
        )


class StraightSteering(SteeringMethod):
    """Joins configurations by geodesics (:class:`StraightPaths`); joins every pair."""

    kind = "straight"

    def steer(self, Q0, Q1):
        paths = StraightPaths(self.space, Q0, Q1)
        return paths, np.ones(len(paths), dtype=bool)

    def paths(self, Q0, Q1, params):
        return StraightPaths(self.space, Q0, Q1)

    def reversed(self) -> SteeringMethod:
        return self  # the reverse of a geodesic is the geodesic back
