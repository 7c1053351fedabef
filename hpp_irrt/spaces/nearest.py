"""Exact nearest-neighbour search under a :class:`~hpp_irrt.spaces.distances.Distance`.

A query asks for the node ``n`` minimising ``d(n → x)`` (the cost of reaching ``x`` from the
tree). Distances with a *lower-bounding embedding* ``e`` (``‖e(a) − e(b)‖ ≤ d``, see
:mod:`hpp_irrt.spaces.distances`) are searched through KD-trees (``scipy.spatial.cKDTree``)
over the embedded nodes: the ``k`` embedded neighbours of ``e(x)`` give candidates whose exact
distances are computed; every other node is at least the ``k``-th embedding distance away,
so the best candidate is proved nearest when it beats that bound, and a ball query of the
best distance settles the other cases. Answers are exact, equal to a brute-force scan.

Growing trees: the logarithmic method (Bentley & Saxe 1980). Nodes go to a small buffer
searched by brute force; a full buffer becomes a KD-tree block, and blocks of equal size
merge like the digits of a binary counter. There are at most ``log2(N / buffer)`` blocks,
each query visits each block once, and every node is re-indexed ``O(log N)`` times: the
cost of a query stays ``O(log² N)`` as the tree grows, instead of the linear scan of the
nodes added since the last full rebuild.

Distances without an embedding fall back to a vectorised brute-force scan: ``O(N)`` exact
distance evaluations per query (about 20 ns per node and query on this project's machines).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .distances import Distance


class _Block:
    """A KD-tree over the embedded nodes ``[start, stop)``."""

    def __init__(self, distance: Distance, nodes: np.ndarray, start: int, stop: int) -> None:
        points, rows = distance.embedding(nodes[start:stop], all_signs=True)
        self.start, self.stop = start, stop
        self.owner = rows + start  # node index of each embedded point
        self.kd = cKDTree(points, balanced_tree=False, compact_nodes=False)

    @property
    def size(self) -> int:
        return self.stop - self.start


class NearestNeighbours:
    """Exact nearest and k-nearest queries over a growing node array.

    Args:
        distance: the distance ranking nodes (``d(node → query)``).
        buffer: nodes searched by brute force before they are indexed in a block.
        candidates: embedded neighbours fetched per query and block.
    """

    def __init__(self, distance: Distance, buffer: int = 512, candidates: int = 4) -> None:
        self.distance = distance
        self.buffer = int(buffer)
        self.candidates = int(candidates)
        self.enabled = distance.embedding(np.zeros((1, distance.space.nq)), False) is not None
        self._blocks: list[_Block] = []

    @property
    def indexed(self) -> int:
        """Nodes held in KD-tree blocks (the others are scanned)."""
        return self._blocks[-1].stop if self._blocks else 0

    def _refresh(self, nodes: np.ndarray) -> None:
        """Index full buffers as blocks, merging blocks of equal size."""
        while self.enabled and len(nodes) - self.indexed >= self.buffer:
            start = self.indexed
            stop = start + self.buffer
            while self._blocks and self._blocks[-1].size <= stop - start:
                start = self._blocks.pop().start
            self._blocks.append(_Block(self.distance, nodes, start, stop))

    def _scan(self, Q: np.ndarray, nodes: np.ndarray, offset: int) -> tuple[np.ndarray, np.ndarray]:
        D = self.distance.pairwise(nodes, Q)  # (N, K): d(node → query)
        idx = np.argmin(D, axis=0)
        return idx + offset, D[idx, np.arange(len(Q))]

    def nearest(self, Q: np.ndarray, nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Index of and exact distance to the nearest row of ``nodes`` for each row of ``Q``."""
        Q = np.atleast_2d(Q)
        self._refresh(nodes)
        if not self._blocks:
            return self._scan(Q, nodes, 0)
        rows = np.arange(len(Q))
        embedded, _ = self.distance.embedding(Q, all_signs=False)
        best = np.full(len(Q), np.inf)
        idx = np.zeros(len(Q), dtype=np.int64)
        bounds = []
        for block in self._blocks:
            k = min(self.candidates, len(block.owner))
            bound, point = block.kd.query(embedded, k=k)
            bound, point = bound.reshape(len(Q), k), point.reshape(len(Q), k)
            owners = block.owner[point]
            d = self.distance.rows(nodes[owners.ravel()], np.repeat(Q, k, axis=0))
            d = d.reshape(len(Q), k)
            j = np.argmin(d, axis=1)
            better = d[rows, j] < best
            idx[better], best[better] = owners[rows, j][better], d[rows, j][better]
            bounds.append(bound[:, -1])
        if self.indexed < len(nodes):
            recent_idx, recent = self._scan(Q, nodes[self.indexed :], self.indexed)
            better = recent < best
            idx[better], best[better] = recent_idx[better], recent[better]
        # a node of a block other than the candidates is at least that block's bound away
        for block, bound in zip(self._blocks, bounds, strict=True):
            for r in np.flatnonzero(best > bound):
                ball = block.kd.query_ball_point(embedded[r], best[r] * (1 + 1e-9) + 1e-12)
                if not ball:
                    continue
                candidates = np.unique(block.owner[ball])
                dc = self.distance.from_many(nodes[candidates], Q[r])
                c = int(np.argmin(dc))
                if dc[c] < best[r]:
                    idx[r], best[r] = candidates[c], dc[c]
        return idx, best

    def k_nearest(self, q: np.ndarray, k: int, nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The ``k`` nearest rows of ``nodes`` to ``q``, nearest first (exact; ties by index)."""
        q = np.asarray(q, dtype=float)
        n = len(nodes)
        k = min(k, n)
        self._refresh(nodes)
        if not self._blocks:
            return self._k_best(np.arange(n), self.distance.from_many(nodes, q), k)
        embedded, _ = self.distance.embedding(q[None, :], all_signs=False)
        pool = [np.arange(self.indexed, n)]
        for block in self._blocks:
            m = min(2 * k, len(block.owner))
            _, points = block.kd.query(embedded[0], k=m)
            pool.append(block.owner[np.atleast_1d(points)])
        candidates = np.unique(np.concatenate(pool))
        d = self.distance.from_many(nodes[candidates], q)
        radius = np.partition(d, k - 1)[k - 1] if len(d) >= k else np.inf
        pool = [candidates]
        for block in self._blocks:
            pool.append(
                block.owner[block.kd.query_ball_point(embedded[0], radius * (1 + 1e-9) + 1e-12)]
            )
        candidates = np.unique(np.concatenate(pool)).astype(np.int64)
        return self._k_best(candidates, self.distance.from_many(nodes[candidates], q), k)

    @staticmethod
    def _k_best(candidates: np.ndarray, d: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
        order = np.lexsort((candidates, d))[:k]
        return candidates[order], d[order]
