"""Exact nearest-neighbour search under the configuration metric, sublinear in the tree size.

The metric ``d² = ‖W·Δv‖² + w²θ²`` (:mod:`hpp_irrt.spaces.configuration_space`) is not Euclidean,
but it is bounded below by a Euclidean distance in an embedding of the configurations:

- vector coordinates, weighted: ``x ↦ W·x``;
- a unit quaternion ``a`` (SO(3)): ``a ↦ 2w·a``, stored with *both* signs ``±a`` (the same
  rotation), so that ``min ‖2w(a ∓ b)‖² = 8w²(1 − |a·b|) ≤ w²θ²``;
- a unit complex number ``a`` (SO(2)): ``a ↦ w·a``, ``‖w(a − b)‖² = 2w²(1 − a·b) ≤ w²θ²``;

(both from ``arccos(x)² ≥ 2(1 − x)`` on [0, 1]). A KD-tree (``scipy.spatial.cKDTree``)
over the embedded nodes finds the Euclidean nearest node, whose exact distance ``d*`` is
computed; every node nearer than ``d*`` lies within ``d*`` in the embedding, so one ball
query returns all candidates, ranked by their exact distances. The answer is exact.

The KD-tree is static: nodes added since the last build are searched by brute force, and
the tree is rebuilt when they exceed ``rebuild_fraction`` of it (amortised O(N log N)).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .configuration_space import ConfigurationSpace


class NearestNeighbours:
    """Exact nearest and k-nearest queries over a growing node array.

    Args:
        space: the configuration space (metric).
        min_brute: nodes searched by brute force before a KD-tree is built.
        rebuild_fraction: rebuild when the nodes added since the last build exceed this
            fraction of the built ones.
        candidates: embedded neighbours fetched per query; the answer is proved exact when
            the best of them is nearer than the farthest one's embedding distance, else a
            ball query settles it.
    """

    def __init__(
        self,
        space: ConfigurationSpace,
        min_brute: int = 2048,
        rebuild_fraction: float = 0.1,
        candidates: int = 4,
    ) -> None:
        self.space = space
        self.candidates = int(candidates)
        self.min_brute = int(min_brute)
        self.rebuild_fraction = float(rebuild_fraction)
        self._so3 = [b for b in space.blocks if b.kind == "so3"]
        self._so2 = [b for b in space.blocks if b.kind == "so2"]
        self.enabled = len(self._so3) <= 1  # 2^k sign copies for k quaternions: keep k <= 1
        self._kd: cKDTree | None = None
        self._owner = np.zeros(0, dtype=np.int64)  # node index of each embedded point
        self.built = 0  # nodes in the KD-tree

    def embed(self, Q: np.ndarray, signs: bool) -> tuple[np.ndarray, np.ndarray]:
        """Embedded points of ``Q`` (with both quaternion signs if ``signs``) and their rows."""
        space = self.space
        m = space.vector_mask
        parts = [Q[:, m] * space.vector_weights[m]]
        w = space.rotation_weight
        parts += [w * Q[:, b.iq : b.iq + 2] for b in self._so2]
        rows = np.arange(len(Q))
        if not self._so3:
            return np.hstack(parts), rows
        b = self._so3[0]
        quat = 2.0 * w * Q[:, b.iq : b.iq + 4]
        plus = np.hstack([*parts, quat])
        if not signs:
            return plus, rows
        return np.vstack([plus, np.hstack([*parts, -quat])]), np.concatenate([rows, rows])

    def _refresh(self, nodes: np.ndarray) -> None:
        n = len(nodes)
        if n < self.min_brute or n - self.built <= self.rebuild_fraction * max(self.built, 1):
            return
        points, owner = self.embed(nodes, signs=True)
        self._kd = cKDTree(points, balanced_tree=False, compact_nodes=False)
        self._owner = owner
        self.built = n

    def nearest(self, Q: np.ndarray, nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Index of and exact distance to the nearest row of ``nodes`` for each row of ``Q``."""
        Q = np.atleast_2d(Q)
        if not self.enabled:
            return self._brute(Q, nodes)
        self._refresh(nodes)
        if self._kd is None:
            return self._brute(Q, nodes)
        space = self.space
        embedded, _ = self.embed(Q, signs=False)
        k = min(self.candidates, len(self._owner))
        bound, point = self._kd.query(embedded, k=k)
        bound, point = bound.reshape(len(Q), k), point.reshape(len(Q), k)
        owners = self._owner[point]
        d = space.row_distances(np.repeat(Q, k, axis=0), nodes[owners.ravel()]).reshape(len(Q), k)
        j = np.argmin(d, axis=1)
        rows = np.arange(len(Q))
        idx, best = owners[rows, j], d[rows, j]
        if self.built < len(nodes):  # nodes added since the build: brute force
            recent_idx, recent = self._brute(Q, nodes[self.built :])
            better = recent < best
            idx[better], best[better] = recent_idx[better] + self.built, recent[better]
        # any other built node is at least bound[:, -1] away (the embedding bounds the metric
        # from below): rows whose best beats that bound are exact; the others get a ball query
        open_rows = np.flatnonzero(best > bound[:, -1])
        if open_rows.size:
            balls = self._kd.query_ball_point(
                embedded[open_rows], best[open_rows] * (1 + 1e-9) + 1e-12
            )
            for r, ball in zip(open_rows, balls, strict=True):
                candidates = np.unique(self._owner[ball])
                dc = space.distances(Q[r], nodes[candidates])
                c = int(np.argmin(dc))
                if dc[c] < best[r]:
                    idx[r], best[r] = candidates[c], dc[c]
        return idx, best

    def k_nearest(self, q: np.ndarray, k: int, nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The ``k`` nearest rows of ``nodes`` to ``q``, nearest first (exact)."""
        n = len(nodes)
        k = min(k, n)
        self._refresh(nodes)
        if not self.enabled or self._kd is None:
            d = self.space.distances(q, nodes)
            idx = np.argpartition(d, k - 1)[:k] if k < n else np.arange(n)
            order = np.argsort(d[idx], kind="stable")
            return idx[order], d[idx][order]
        embedded, _ = self.embed(np.asarray(q)[None, :], signs=False)
        _, points = self._kd.query(embedded[0], k=min(2 * k, len(self._owner)))
        candidates = np.unique(
            np.concatenate([self._owner[np.atleast_1d(points)], np.arange(self.built, n)])
        )
        d = self.space.distances(q, nodes[candidates])
        radius = np.partition(d, k - 1)[k - 1] if len(d) >= k else np.inf
        ball = self._kd.query_ball_point(embedded[0], radius * (1 + 1e-9) + 1e-12)
        candidates = np.unique(np.concatenate([self._owner[ball], candidates])).astype(np.int64)
        d = self.space.distances(q, nodes[candidates])
        order = np.lexsort((candidates, d))[:k]
        return candidates[order], d[order]

    def _brute(self, Q: np.ndarray, nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        D = self.space.pairwise_distances(Q, nodes)
        idx = np.argmin(D, axis=1)
        return idx, D[np.arange(len(Q)), idx]
