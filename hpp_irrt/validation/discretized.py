"""Discretised validation of local paths: the longest valid prefix of many edges, batched.

A local path of length ``L`` whose robot points move at most ``v`` per unit of parameter
(:meth:`~hpp_irrt.steering.LocalPaths.speed_bound`) is sampled every ``δ = L/n`` with
``n = ceil(L·v / (resolution·κ))`` — ``κ`` the space's point speed of straight paths, so a
straight path is sampled every ``resolution`` metres of the natural metric, and a curve whose
points move faster gets proportionally more samples. Samples of all edges are checked
together, in batched calls of ``first_chunk`` samples per edge, then twice as many at each
call up to ``chunk``, so that an edge stops costing checks at its first collision: in a
planner's tree most extensions are blocked at their very first sample, and those cost one
check. The result of an edge is the parameter of its last valid sample: its *longest valid
prefix* (HPP's ``PathValidation``); it does not depend on the chunk sizes. The start of each
local path is assumed valid (it is a tree node).

Certified edges
    Between two samples ``δ`` apart no robot point moves more than ``v·δ ≤ resolution·κ``;
    every intermediate pose is within ``m = ½·resolution·κ`` of a checked sample
    (:func:`certified_margin`). Samples checked with that security margin certify the whole
    edge — at the price of a free space shrunk by ``m`` everywhere, which is what the
    continuous validation (:mod:`.continuous`) avoids.
"""

from __future__ import annotations

import numpy as np

from ..steering.local_path import LocalPaths
from .base import PREFIXES, EdgeResults, PathValidation, Prefix
from .collision import CollisionChecker

__all__ = ["DiscretizedPathValidation", "EdgeResults", "certified_margin"]


def certified_margin(resolution: float, point_speed: float) -> float:
    """Security margin (m) that makes discretised checks every ``resolution`` metres of
    straight path certified, for robot points moving ``point_speed`` (κ) per metre."""
    return 0.5 * resolution * point_speed


class DiscretizedPathValidation(PathValidation):
    """Validate local paths by samples every ``resolution`` (see the module docstring).

    Args:
        checker: the validity checker (its security margin decides whether edges are
            certified: ``certified`` says whether it is at least :func:`certified_margin`).
        resolution: sample spacing on straight paths, natural-metric metres.
        chunk: most samples per edge per batched call.
        first_chunk: samples per edge in the first call (then doubled at each call).
    """

    kind = "discretized"

    def __init__(
        self,
        checker: CollisionChecker,
        resolution: float,
        chunk: int = 32,
        first_chunk: int = 1,
    ) -> None:
        super().__init__(checker, resolution)
        if not 1 <= first_chunk <= chunk:
            raise ValueError(f"need 1 <= first_chunk <= chunk, got {first_chunk}, {chunk}")
        self.chunk = int(chunk)
        self.first_chunk = int(first_chunk)

    @property
    def certified(self) -> bool:
        """Whether accepted edges are collision free between their samples too."""
        needed = certified_margin(self.resolution, self.space.point_speed)
        return bool(self.checker.security_margin >= needed * (1 - 1e-12))

    def samples(self, paths: LocalPaths) -> np.ndarray:
        """Number of samples ``n`` of each local path (0 for a path of length 0)."""
        step = self.resolution * self.space.point_speed
        if not np.isfinite(step):  # no point-speed bound: space metric spacing
            speed, step = np.ones(len(paths)), self.resolution
        else:
            speed = paths.speed_bound()
        return np.ceil(paths.length * speed / step - 1e-9).astype(np.int64)

    def validate(self, paths: LocalPaths, prefix: Prefix = "longest") -> EdgeResults:
        """Longest valid prefix of each local path (the first sample that collides ends it,
        so ``"found"`` is the longest too); ``prefix="none"`` checks the end of each path
        first, and a path whose end collides stops there with ``t = 0``."""
        if prefix not in PREFIXES:
            raise ValueError(f"prefix must be one of {PREFIXES}, got {prefix!r}")
        n = self.samples(paths)
        last = np.zeros(len(paths), dtype=np.int64)  # index of the last valid sample
        alive = np.flatnonzero(n > 0)
        if prefix == "none" and alive.size:
            far = alive[n[alive] > 1]
            ends = self.checker.collisions(paths.Q1[far])
            alive = np.setdiff1d(alive, far[ends], assume_unique=True)
        j0, size = 1, self.first_chunk
        while alive.size:
            counts = np.minimum(size, n[alive] - j0 + 1)
            edge = np.repeat(alive, counts)
            starts = np.cumsum(counts) - counts
            j = j0 + np.arange(edge.size) - np.repeat(starts, counts)
            points = paths.eval(edge, j / n[edge] * paths.length[edge])
            hits = self.checker.collisions(points)
            last[alive] = j0 + counts - 1
            hit_edges, first = np.unique(edge[hits], return_index=True)
            last[hit_edges] = j[hits][first] - 1
            done = np.isin(alive, hit_edges) | (j0 + counts - 1 >= n[alive])
            alive = alive[~done]
            j0 += size
            size = min(2 * size, self.chunk)
        t = np.where(n > 0, last / np.maximum(n, 1), 1.0) * paths.length
        t = np.where(last >= n, paths.length, t)  # exact end for a valid path
        q = paths.eval(np.arange(len(paths)), t)
        q[last >= n] = paths.Q1[last >= n]
        return EdgeResults(t, q, paths.length.copy())
