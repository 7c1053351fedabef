"""Edge validation: the longest valid prefix of many edges, in batched collision calls.

An edge ``q0 → q1`` (a geodesic of the configuration space) of metric length ``d`` is
discretised into ``n = ceil(d / resolution)`` samples at ``t = 1/n, 2/n, …, 1`` (``q0`` is
assumed valid: it is a tree node). Samples of all edges are checked together, in batched
calls of ``first_chunk`` samples per edge, then twice as many at each call up to ``chunk``,
so that an edge stops costing checks at its first collision: in a planner's tree most
extensions are blocked at their very first sample (a node against an obstacle extending
toward it), and those cost one check, not a whole edge. The result of an edge is the
parameter of its last valid sample: its *longest valid prefix* (HPP's ``PathValidation``);
it does not depend on the chunk sizes.

Certified edges
    With rotation weight ``w`` and robot radius ``r``, a step of metric length ``δ`` moves
    every point of the body along a curve of length at most ``δ·√(1 + r²/w²)``; every
    intermediate pose is therefore within ``m = ½·δ·√(1 + r²/w²)`` of a checked sample. If
    samples are checked with a security margin ``m`` (:func:`certified_margin`), the whole
    edge is collision free, not only its samples — which is why tests re-checking our paths
    at a finer resolution never find a graze.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..spaces.configuration_space import ConfigurationSpace
from .collision import CollisionChecker


def certified_margin(resolution: float, robot_radius: float, rotation_weight: float) -> float:
    """Security margin (m) that makes discretised edge checks at ``resolution`` continuous."""
    return 0.5 * resolution * math.sqrt(1.0 + (robot_radius / rotation_weight) ** 2)


@dataclass
class EdgeResults:
    """Validation of K edges: last valid parameter, configuration there, edge lengths."""

    t: np.ndarray  # (K,) in [0, 1]; 1 means the whole edge is valid
    q: np.ndarray  # (K, nq) configuration at t
    length: np.ndarray  # (K,) metric length of each whole edge

    @property
    def valid(self) -> np.ndarray:
        return self.t >= 1.0


class DiscretizedPathValidation:
    """Validate geodesic edges by discretisation at ``resolution`` (metric units).

    Args:
        space: the configuration space.
        checker: the validity checker (its security margin decides whether edges are
            certified, see the module docstring).
        resolution: largest metric distance between consecutive checked samples.
        chunk: most samples per edge per batched call.
        first_chunk: samples per edge in the first call (then doubled at each call).
    """

    def __init__(
        self,
        space: ConfigurationSpace,
        checker: CollisionChecker,
        resolution: float,
        chunk: int = 32,
        first_chunk: int = 1,
    ) -> None:
        if not resolution > 0:
            raise ValueError(f"resolution must be > 0, got {resolution}")
        if not 1 <= first_chunk <= chunk:
            raise ValueError(f"need 1 <= first_chunk <= chunk, got {first_chunk}, {chunk}")
        self.space, self.checker = space, checker
        self.resolution = float(resolution)
        self.chunk = int(chunk)
        self.first_chunk = int(first_chunk)

    def validate_edges(self, Q0: np.ndarray, Q1: np.ndarray) -> EdgeResults:
        """Longest valid prefix of each edge ``Q0[k] → Q1[k]``."""
        Q0, Q1 = np.atleast_2d(Q0), np.atleast_2d(Q1)
        V = self.space.differences(Q0, Q1)
        length = self.space.weighted_norms(V)
        n = np.ceil(length / self.resolution).astype(np.int64)
        last = np.zeros(len(Q0), dtype=np.int64)  # index of the last valid sample
        alive = np.flatnonzero(n > 0)
        j0, size = 1, self.first_chunk
        while alive.size:
            counts = np.minimum(size, n[alive] - j0 + 1)
            edge = np.repeat(alive, counts)
            starts = np.cumsum(counts) - counts
            j = j0 + np.arange(edge.size) - np.repeat(starts, counts)
            points = self.space.along(Q0, V, edge, j / n[edge])
            hits = self.checker.collisions(points)
            last[alive] = j0 + counts - 1
            hit_edges, first = np.unique(edge[hits], return_index=True)
            last[hit_edges] = j[hits][first] - 1
            done = np.isin(alive, hit_edges) | (j0 + counts - 1 >= n[alive])
            alive = alive[~done]
            j0 += size
            size = min(2 * size, self.chunk)
        t = np.where(n > 0, last / np.maximum(n, 1), 1.0)
        q = self.space.integrates(Q0, t[:, None] * V)
        return EdgeResults(t, q, length)

    def validate(self, q0: np.ndarray, q1: np.ndarray) -> tuple[float, np.ndarray]:
        """Longest valid prefix of one edge: ``(t, q(t))``."""
        result = self.validate_edges(q0[None, :], q1[None, :])
        return float(result.t[0]), result.q[0]
