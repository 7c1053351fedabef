"""The search tree: preallocated node arrays, parents, edges, labels and neighbour search.

Nodes live in one ``(capacity, nq)`` array that doubles when full, so adding a node is
O(1). The edge into each node is stored as its steering method's parameters
(``LocalPaths.params``: none for straight edges, the inner control points of a Bézier
curve), so the local path is rebuilt exactly from the two nodes. Nearest-neighbour queries
rank nodes by the tree's distance ``d(node → q)``, exactly and without a Python loop over
nodes (:mod:`hpp_irrt.spaces.nearest`).

Labels (paper §3.2.6) are per-node arrays: ``collisions`` (extensions from this node that
met an obstacle), ``extensions`` (attempts), ``goal_distance`` (metric distance to the goal).
Two counters sum them up for the whole tree: ``attempts`` (extensions tried) and
``advances`` (those valid to their end), which decide whether an adaptive extension adds
the prefixes of blocked ones (:func:`~hpp_irrt.planners.extension.adds_prefixes`).
"""

from __future__ import annotations

import numpy as np

from ..spaces.configuration_space import ConfigurationSpace
from ..spaces.distances import Distance
from ..spaces.nearest import NearestNeighbours


class Tree:
    """A tree of configurations rooted at ``root``.

    Args:
        space: the configuration space.
        root: the root configuration.
        distance: ranks nodes in nearest-neighbour queries (default: the space's metric).
        n_params: parameters stored per edge (the steering method's ``n_params``).
        capacity: initial node capacity (doubles when full).
        approximation: ``ε`` of the nearest-neighbour search (0: exact;
            :class:`~hpp_irrt.spaces.nearest.NearestNeighbours`).
        scan: how an approximate search scans the newest nodes (``NearestNeighbours``).
    """

    def __init__(
        self,
        space: ConfigurationSpace,
        root: np.ndarray,
        distance: Distance | None = None,
        n_params: int = 0,
        capacity: int = 1024,
        approximation: float = 0.0,
        scan: str = "embedded",
    ) -> None:
        self.space = space
        self.distance = distance if distance is not None else space.metric
        self._nodes = np.empty((capacity, space.nq))
        self._params = np.zeros((capacity, n_params))
        self._parents = np.empty(capacity, dtype=np.int64)
        self.collisions = np.zeros(capacity, dtype=np.int64)
        self.extensions = np.zeros(capacity, dtype=np.int64)
        self.goal_distance = np.full(capacity, np.inf)
        #: order in which nodes were added, as the planner iteration that added them
        self.iteration = np.zeros(capacity, dtype=np.int64)
        self._index = NearestNeighbours(self.distance, approximation=approximation, scan=scan)
        #: extensions tried from this tree's nodes, and those valid to their end
        self.attempts, self.advances = 0, 0
        self.n = 0
        self.add(root, -1)

    def __len__(self) -> int:
        return self.n

    @property
    def approximation(self) -> float:
        """``ε`` of the nearest-neighbour search (0: exact)."""
        return self._index.approximation

    @property
    def scan(self) -> str:
        """How an approximate search scans the newest nodes."""
        return self._index.scan

    @property
    def nodes(self) -> np.ndarray:
        """Configurations of the nodes, shape (n, nq) (a view: do not modify)."""
        return self._nodes[: self.n]

    @property
    def params(self) -> np.ndarray:
        """Steering parameters of the edge into each node, shape (n, n_params)."""
        return self._params[: self.n]

    @property
    def parents(self) -> np.ndarray:
        """Parent index of each node (-1 for the root)."""
        return self._parents[: self.n]

    def _grow(self, needed: int) -> None:
        capacity = len(self._nodes)
        if needed <= capacity:
            return
        while capacity < needed:
            capacity *= 2

        def grown(old: np.ndarray, fill: float = 0) -> np.ndarray:
            new = np.full((capacity, *old.shape[1:]), fill, dtype=old.dtype)
            new[: self.n] = old[: self.n]
            return new

        for name in ("_nodes", "_params", "_parents", "collisions", "extensions", "iteration"):
            setattr(self, name, grown(getattr(self, name)))
        self.goal_distance = grown(self.goal_distance, np.inf)

    def add(
        self, q: np.ndarray, parent: int, iteration: int = 0, params: np.ndarray | None = None
    ) -> int:
        """Add one node; returns its index."""
        params = None if params is None else np.asarray(params)[None, :]
        return int(self.add_many(np.asarray(q)[None, :], np.array([parent]), iteration, params)[0])

    def add_many(
        self,
        Q: np.ndarray,
        parents: np.ndarray,
        iteration: int = 0,
        params: np.ndarray | None = None,
    ) -> np.ndarray:
        """Add nodes ``Q`` with parents ``parents`` (and their edges' ``params``)."""
        m = len(Q)
        self._grow(self.n + m)
        idx = np.arange(self.n, self.n + m)
        self._nodes[idx] = Q
        self._parents[idx] = parents
        if params is not None and self._params.shape[1]:
            self._params[idx] = params
        self.iteration[idx] = iteration
        self.n += m
        return idx

    def nearest_many(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Index of and distance to the nearest node of each row of ``Q`` (exact)."""
        return self._index.nearest(np.atleast_2d(Q), self.nodes)

    def nearest(self, q: np.ndarray) -> tuple[int, float]:
        idx, dist = self.nearest_many(np.asarray(q)[None, :])
        return int(idx[0]), float(dist[0])

    def k_nearest(self, q: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
        """The ``k`` nearest nodes to ``q`` (fewer if the tree is smaller), nearest first."""
        return self._index.k_nearest(np.asarray(q), k, self.nodes)

    def path_to_root(self, i: int) -> np.ndarray:
        """Node indices from the root to node ``i``."""
        chain = []
        while i >= 0:
            chain.append(i)
            i = int(self._parents[i])
        return np.array(chain[::-1], dtype=np.int64)

    def edges(self) -> tuple[np.ndarray, np.ndarray]:
        """``(parent, child)`` index arrays of every edge."""
        child = np.arange(1, self.n)
        return self.parents[1:].copy(), child
