"""Exact nearest-neighbour search under a :class:`~hpp_irrt.spaces.distances.Distance`.

A query asks for the node ``n`` minimising ``d(n → x)`` (the cost of reaching ``x`` from the
tree). Distances with a *lower-bounding embedding* ``e`` (``‖e(a) − e(b)‖ ≤ d``, see
:mod:`hpp_irrt.spaces.distances`) are searched through KD-trees (``scipy.spatial.cKDTree``)
over the embedded nodes: the embedded nearest node gives an upper bound ``U`` (its exact
distance); every node nearer than ``U`` lies within ``U`` in the embedding, so a ball query
of radius ``U`` returns all the candidates, whose exact distances settle the answer.
Answers are exact, equal to a brute-force scan. The scan itself (small trees, and the newest
nodes) computes exact distances only where a cheap lower bound (dot products) does not rule
a node out.

Growing trees: the logarithmic method (Bentley & Saxe 1980). Nodes go to a small buffer
searched by brute force; a full buffer becomes a KD-tree block, which absorbs the blocks
before it while the last of them is at most ``merge_ratio`` (``r``) times its size
(``r = 1`` merges blocks of equal size, like the digits of a binary counter). Consecutive
blocks then shrink by more than ``r``: at most ``log_max(r,2)(N / buffer) + 1`` blocks,
each query visits each block once, and every node is re-indexed ``O(r·log N)`` times — the
cost of a query stays ``O(log² N)`` as the tree grows, instead of the linear scan of the
nodes added since the last full rebuild. Fewer, larger blocks answer faster: a 7-D KD-tree
query costs about ``N^0.66``, and each block adds a fixed cost (a 512-node block about
0.18 ms per batch of 32 queries, as much as 8 k more nodes in the large block). With
``r = 4`` (the default) ``benchmarks/tree_growth.py`` (interleaved rates, two runs each)
gives 0.51 of the 1 k rate at 100 k nodes against 0.46 for ``r = 1``, for twice the
indexing time (0.37 s against 0.18 s over 100 k insertions).

Approximate answers (``approximation = ε > 0``): RRT needs no exact nearest neighbour.
Each block answers one KD-tree query per search, for its ``(1 + ε)``-approximate nearest
embedded point (scipy's ``eps``), with no second query to settle it. The buffer's scan
takes the ``k`` nearest embedded nodes, from the nodes' embeddings kept as they arrive (one
matrix product, ``k`` argmins); exact distances rank all the candidates. Against the exact
buffer scan, on RRT trees, 32 queries per call, one process timing both in turn: doors
0.55× the time at 300 nodes and 0.58× at 1 000, crate 0.62× and 0.65×, the same node as the
exact search for 99.3–100 % of the queries. The nodes of a 100 k RRT tree of hole 0.22
(three blocks), 100 batches of 32 uniform queries: ``ε = 0.1`` answers 2.7× faster than
the exact search, the node found is 0.4 % farther on average than the exact nearest (99th
percentile 4.5 %, worst 6.6 %), and the same node for 78 % of the queries.

Distances without an embedding fall back to a vectorised brute-force scan: ``O(N)`` exact
distance evaluations per query (about 20 ns per node and query on this project's machines).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .distances import Distance

#: how an approximate search scans the buffer (``NearestNeighbours(scan=...)``)
SCANS = ("embedded", "exact")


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
        k: embedded neighbours fetched per query and block in a first KD-tree call (and
            from the buffer's scan of an approximate search).
        merge_ratio: a new block absorbs the one before it while that one is at most this
            many times its size (>= 1; module docstring).
        approximation: ``ε`` of the approximate answers (0: exact answers; module
            docstring).
        scan: how an approximate search scans the buffer: ``"embedded"`` (the kept
            embeddings, module docstring) or ``"exact"`` (exact distances, as before
            ``fc08e9a``: records made then replay with it).
    """

    def __init__(
        self,
        distance: Distance,
        buffer: int = 512,
        k: int = 4,
        merge_ratio: float = 4.0,
        approximation: float = 0.0,
        scan: str = "embedded",
    ) -> None:
        if scan not in SCANS:
            raise ValueError(f"scan must be 'embedded' or 'exact', got {scan!r}")
        self.scan = scan
        if not merge_ratio >= 1.0:
            raise ValueError(f"merge_ratio must be >= 1, got {merge_ratio}")
        if not 0.0 <= approximation < np.inf:
            raise ValueError(f"approximation must be finite and >= 0, got {approximation}")
        self.approximation = float(approximation)
        self.distance = distance
        self.buffer = int(buffer)
        self.k = int(k)
        self.merge_ratio = float(merge_ratio)
        self.enabled = distance.embedding(np.zeros((1, distance.space.nq)), False) is not None
        self._blocks: list[_Block] = []
        # approximate scans: the embedded nodes (both signs of a quaternion side by side),
        # about the first node's embedding (small values keep the matrix product's rounding
        # small in a scene hundreds of units across), and their squared norms
        self._points = np.zeros((0, 0, 0))
        self._norms = np.zeros((0, 0))
        self._cached = 0
        self._origin: np.ndarray | None = None

    @property
    def indexed(self) -> int:
        """Nodes held in KD-tree blocks (the others are scanned)."""
        return self._blocks[-1].stop if self._blocks else 0

    def _refresh(self, nodes: np.ndarray) -> None:
        """Index full buffers as blocks, each absorbing the blocks before it that are at most
        ``merge_ratio`` times as large."""
        while self.enabled and len(nodes) - self.indexed >= self.buffer:
            start = self.indexed
            stop = start + self.buffer
            while self._blocks and self._blocks[-1].size <= self.merge_ratio * (stop - start):
                start = self._blocks.pop().start
            self._blocks.append(_Block(self.distance, nodes, start, stop))

    def _scan(self, Q: np.ndarray, nodes: np.ndarray, offset: int) -> tuple[np.ndarray, np.ndarray]:
        """Brute force: exact distances where a cheap lower bound does not rule a node out."""
        low = self.distance.lower_pairwise(nodes, Q)  # (N, K) squared lower bounds
        if low is None:
            D = self.distance.pairwise(nodes, Q)  # (N, K): d(node → query)
            idx = np.argmin(D, axis=0)
            return idx + offset, D[idx, np.arange(len(Q))]
        k = np.arange(len(Q))
        guess = np.argmin(low, axis=0)
        bound = self.distance.rows(nodes[guess], Q)
        # the guess itself always qualifies: far from the origin (a scene hundreds of units
        # across) the rounded lower bound of a node may exceed its rounded exact distance
        limit = np.maximum(bound * bound * (1 + 1e-9) + 1e-12, low[guess, k])
        rows, cols = np.nonzero(low <= limit[None, :])
        d = self.distance.rows(nodes[rows], Q[cols])
        order = np.lexsort((rows, d, cols))  # per query: nearest first, ties by index
        first = order[np.r_[True, cols[order][1:] != cols[order][:-1]]]
        idx, best = guess.copy(), bound.copy()
        idx[cols[first]], best[cols[first]] = rows[first], d[first]
        return idx + offset, best[k]

    def _nearest_embedded(self, Q: np.ndarray, nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Approximate answers: the buffer's nearest (:meth:`_scan_embedded`, or the exact
        :meth:`_scan`) and each block's ``(1 + ε)``-approximate nearest embedded point,
        ranked by their exact distances."""
        n, K = len(nodes), len(Q)
        embedded, _ = self.distance.embedding(Q, all_signs=False)
        start = self.indexed
        if start < n and self.scan == "exact":
            idx, best = self._scan(Q, nodes[start:], start)
        elif start < n:
            idx, best = self._scan_embedded(Q, embedded, nodes)
        else:
            idx, best = np.zeros(K, dtype=np.int64), np.full(K, np.inf)
        for block in self._blocks:  # exact distances bound each block's search
            bound = best.max() * (1 + 1e-9) + 1e-12
            e, p = block.kd.query(embedded, k=1, distance_upper_bound=bound, eps=self.approximation)
            found = np.flatnonzero(np.isfinite(e))
            owner = block.owner[p[found]]
            d = self.distance.rows(nodes[owner], Q[found])
            better = (d < best[found]) | ((d == best[found]) & (owner < idx[found]))
            idx[found[better]], best[found[better]] = owner[better], d[better]
        return idx, best

    def _scan_embedded(
        self, Q: np.ndarray, embedded: np.ndarray, nodes: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """The buffer's ``k`` nearest embedded nodes of each query (``‖p − e‖² − ‖e‖²`` by
        one matrix product over the kept embeddings), the nearest of them by exact distance
        (ties: the lowest index)."""
        self._embed(nodes)
        start, n, K = self.indexed, len(nodes), len(Q)
        signs, dim = self._points.shape[1:]
        D = (embedded - self._origin) @ self._points[start:n].reshape(-1, dim).T
        D *= -2.0
        D += self._norms[start:n].reshape(-1)
        k = min(self.k, D.shape[1])
        rows = np.empty((K, k), dtype=np.int64)
        for j in range(k):  # k argmins: numpy's argpartition costs 40x one of them
            rows[:, j] = D.argmin(axis=1)
            D[np.arange(K), rows[:, j]] = np.inf
        candidates = start + rows // signs
        d = self.distance.rows(nodes[candidates.ravel()], np.repeat(Q, k, axis=0)).reshape(K, k)
        col = np.lexsort((candidates, d))[:, 0]  # per query: nearest, ties by index
        return candidates[np.arange(K), col], d[np.arange(K), col]

    def _embed(self, nodes: np.ndarray) -> None:
        """Keep the embeddings of the nodes added since the last call (approximate scans)."""
        n = len(nodes)
        if self._cached >= n:
            return
        new = nodes[self._cached : n]
        points, _ = self.distance.embedding(new, all_signs=True)
        if self._origin is None:
            self._origin = points[0].copy()
        points = points - self._origin
        points = points.reshape(-1, len(new), points.shape[1]).transpose(1, 0, 2)
        if len(self._points) < n:
            grown = np.zeros((max(2 * len(self._points), n, 64), *points.shape[1:]))
            norms = np.zeros(grown.shape[:2])
            if self._cached:
                grown[: self._cached] = self._points[: self._cached]
                norms[: self._cached] = self._norms[: self._cached]
            self._points, self._norms = grown, norms
        self._points[self._cached : n] = points
        self._norms[self._cached : n] = (points * points).sum(-1)
        self._cached = n

    def nearest(self, Q: np.ndarray, nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Index of and exact distance to the nearest row of ``nodes`` for each row of ``Q``
        (ties: the lowest index).

        The buffer's scan gives an upper bound ``U`` per query; each block is then searched
        by :meth:`_search_block` (embedded ``k``-nearest points, exact distances of those),
        all queries at once."""
        Q = np.atleast_2d(Q)
        self._refresh(nodes)
        if self.enabled and self.approximation > 0:
            return self._nearest_embedded(Q, nodes)
        if not self._blocks:
            return self._scan(Q, nodes, 0)
        embedded, _ = self.distance.embedding(Q, all_signs=False)
        if self.indexed < len(nodes):
            idx, best = self._scan(Q, nodes[self.indexed :], self.indexed)
        else:
            idx, best = np.zeros(len(Q), dtype=np.int64), np.full(len(Q), np.inf)
        for block in self._blocks:  # the largest first: its answers bound the others' search
            self._search_block(block, embedded, Q, nodes, idx, best)
        return idx, best

    def _search_block(
        self,
        block: _Block,
        embedded: np.ndarray,
        Q: np.ndarray,
        nodes: np.ndarray,
        idx: np.ndarray,
        best: np.ndarray,
    ) -> None:
        """Improve ``idx`` / ``best`` (in place) with the nodes of ``block``.

        The ``k`` nearest embedded points of each query get exact distances; a query is
        settled once its ``k``-th embedded distance is at least its best exact distance
        (every other point of the block is at least that far in the embedding, so at least
        that far under the distance); the others ask again with ``k`` four times larger.
        The embedding is tight near the query, so ``k = 4`` settles almost every query in
        one KD-tree call (no ball queries, no Python loop over queries); the largest best
        distance bounds the KD-tree's search (points beyond it cannot be nearer), which
        makes the blocks after the first nearly free."""
        points = len(block.owner)
        todo, k = np.arange(len(Q)), min(self.k, points)
        while todo.size:
            bound = best[todo].max() * (1 + 1e-9) + 1e-12  # inf until every query has one
            e, p = block.kd.query(embedded[todo], k=k, distance_upper_bound=bound)
            e, p = e.reshape(todo.size, k), p.reshape(todo.size, k)
            found = np.isfinite(e)  # points beyond the bound are not returned
            owners = block.owner[np.where(found, p, 0)]
            d = np.full(e.shape, np.inf)
            d[found] = self.distance.rows(nodes[owners[found]], Q[todo][np.nonzero(found)[0]])
            col = np.lexsort((owners, d))[:, 0]  # per query: nearest, ties by index
            rows = np.arange(todo.size)
            dd, oo = d[rows, col], owners[rows, col]
            better = (dd < best[todo]) | ((dd == best[todo]) & (oo < idx[todo]))
            idx[todo[better]], best[todo[better]] = oo[better], dd[better]
            if k >= points:
                return
            todo = todo[e[:, -1] <= best[todo] * (1 + 1e-9) + 1e-12]
            k = min(4 * k, points)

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
