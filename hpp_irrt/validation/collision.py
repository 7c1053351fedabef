"""Configuration validity: bounds and collisions, one at a time or in batches, and clearance.

All checks are Pinocchio batch calls into Coal: :func:`pinocchio.computeCollisions` for one
configuration, a :class:`pinocchio.GeometryPool` (or a broad-phase pool) and
:func:`pinocchio.computeCollisionsInParallel` for many, :func:`pinocchio.computeDistances`
for clearance. Nothing loops over collision pairs in Python.

Security margin
    Two geometries closer than ``security_margin`` (m) count as colliding: the user's margin,
    honoured by every check. Batched checks can also be made at a larger margin
    (``collisions(Q, margin=...)``): one pool of geometry data per margin, built on first use —
    the ladder of margins of the continuous edge validation
    (:mod:`hpp_irrt.validation.continuous`). The discretised validator
    (:mod:`hpp_irrt.validation.discretized`) instead certifies its edges with the checker's
    own margin: see :func:`hpp_irrt.validation.certified_margin`.

History-free verdicts
    Pinocchio's ``GeometryData`` enables Coal's cached GJK guess: each query of a pair
    starts from the previous query's separating direction. Near contact (a tree node
    stopped against an obstacle) the verdict then depends on which configurations that
    ``GeometryData`` saw before — and in a parallel batch, on which thread got which
    configuration. Every checker here turns the cache off, so validity is a function of
    the configuration alone and a recorded session replays to the same tree.
"""

from __future__ import annotations

import os
import time
import warnings
from dataclasses import dataclass, field

import coal
import numpy as np
import pinocchio as pin

from ..spaces.configuration_space import ConfigurationSpace


def history_free(geometry_data: pin.GeometryData, security_margin: float) -> None:
    """Set the margin of every collision request and make each query independent of the
    previous ones (no cached GJK guess; see the module docstring)."""
    for request in geometry_data.collisionRequests:
        request.security_margin = security_margin
        request.gjk_initial_guess = coal.GJKInitialGuess.DefaultGuess
        with warnings.catch_warnings():  # the flag is deprecated but still read by Coal 3
            warnings.simplefilter("ignore", DeprecationWarning)
            request.enable_cached_gjk_guess = False


#: batches smaller than this are checked on one thread
PARALLEL_MIN = 256

#: with ``broadphase=None`` the checker's pools use Coal's dynamic AABB tree from this many
#: collision pairs on (measured on batches of random configurations, one thread: 2.0× faster
#: on the silencer's 280 pairs, 1.3–1.6× slower on the apartment's 41 and the crate's 18)
BROADPHASE_MIN_PAIRS = 100


@dataclass
class CollisionStats:
    """Counters of the checks performed (configurations, not pairs) and time inside them."""

    checks: int = 0
    batch_calls: int = 0
    seconds: float = 0.0

    def reset(self) -> None:
        self.checks, self.batch_calls, self.seconds = 0, 0, 0.0


@dataclass
class Clearance:
    """Smallest distance between the robot and the obstacles, and the pair realising it."""

    distance: float
    robot_geometry: str
    obstacle_geometry: str
    #: nearest points on the robot and on the obstacle (world frame, m)
    robot_point: np.ndarray = field(repr=False)
    obstacle_point: np.ndarray = field(repr=False)


class CollisionChecker:
    """Validity checker: a configuration is valid if within bounds and collision free.

    Args:
        space: the configuration space (bounds).
        geometry_model: robot + obstacle geometries with their collision pairs.
        security_margin: distance (m) under which two geometries count as colliding.
        n_threads: threads of the batched calls (default: the machine's cores).
        broadphase: use Coal's dynamic AABB tree in batched calls (faster with many
            obstacles) instead of testing every pair; ``None`` (default): from
            :data:`BROADPHASE_MIN_PAIRS` collision pairs on. Verdicts are the same, margins
            included.
    """

    def __init__(
        self,
        space: ConfigurationSpace,
        geometry_model: pin.GeometryModel,
        security_margin: float = 0.0,
        n_threads: int | None = None,
        broadphase: bool | None = None,
    ) -> None:
        self.space = space
        self.model = space.model
        self.geometry_model = geometry_model
        self.security_margin = float(security_margin)
        self.n_threads = int(n_threads or os.cpu_count() or 1)
        if broadphase is None:
            broadphase = len(geometry_model.collisionPairs) >= BROADPHASE_MIN_PAIRS
        self.broadphase = bool(broadphase)
        self.data = self.model.createData()
        self.geometry_data = geometry_model.createData()
        history_free(self.geometry_data, self.security_margin)
        self.pool = self._make_pool(self.security_margin)
        #: pools of geometry data by security margin (the checker's own, and those asked for)
        self._pools = {self.security_margin: self.pool}
        self.stats = CollisionStats()
        #: threads used by batched calls (<= n_threads); an interactive session lowers it to
        #: leave a core to the device loop
        self.threads = self.n_threads

    def _make_pool(self, margin: float):
        pool_type = (
            pin.BroadPhaseManagerPool_DynamicAABBTreeCollisionManager
            if self.broadphase
            else pin.GeometryPool
        )
        pool = pool_type(self.model, self.geometry_model, self.n_threads)
        for gdata in pool.getGeometryDatas():
            history_free(gdata, margin)
        return pool

    def pool_for(self, margin: float | None = None):
        """The pool whose requests use security ``margin`` (m; ``None``: the checker's own),
        built on first use, history-free like every other."""
        margin = self.security_margin if margin is None else float(margin)
        pool = self._pools.get(margin)
        if pool is None:
            if not (np.isfinite(margin) and margin >= 0):
                raise ValueError(f"security margin must be finite and >= 0, got {margin}")
            pool = self._pools[margin] = self._make_pool(margin)
        return pool

    # -- single configurations -------------------------------------------------------------
    def in_collision(self, q: np.ndarray) -> bool:
        """Whether ``q`` is in collision (bounds not checked)."""
        start = time.perf_counter()
        hit = pin.computeCollisions(
            self.model, self.data, self.geometry_model, self.geometry_data, q, True
        )
        self.stats.seconds += time.perf_counter() - start
        self.stats.checks += 1
        return bool(hit)

    def is_valid(self, q: np.ndarray) -> bool:
        """Within bounds and collision free."""
        return bool(self.space.within_bounds(q)[0]) and not self.in_collision(q)

    def colliding_pairs(self, q: np.ndarray, margin: float | None = None) -> list[tuple[str, str]]:
        """Names of every colliding pair at ``q`` (for error messages and viewers), with the
        checker's security margin or ``margin``."""
        gdata = self.geometry_data
        if margin is not None and float(margin) != self.security_margin:
            gdata = self.geometry_model.createData()
            history_free(gdata, float(margin))
        pin.computeCollisions(self.model, self.data, self.geometry_model, gdata, q, False)
        objects = self.geometry_model.geometryObjects
        pairs = []
        for k, pair in enumerate(self.geometry_model.collisionPairs):
            if gdata.collisionResults[k].isCollision():
                pairs.append((objects[pair.first].name, objects[pair.second].name))
        return pairs

    def clearance(self, q: np.ndarray) -> Clearance:
        """Smallest robot–obstacle distance at ``q`` (negative in penetration), via Coal."""
        pin.computeDistances(self.model, self.data, self.geometry_model, self.geometry_data, q)
        results = self.geometry_data.distanceResults
        k = int(np.argmin([r.min_distance for r in results]))
        pair = self.geometry_model.collisionPairs[k]
        objects = self.geometry_model.geometryObjects
        result = results[k]
        return Clearance(
            float(result.min_distance),
            objects[pair.first].name,
            objects[pair.second].name,
            np.array(result.getNearestPoint1()),
            np.array(result.getNearestPoint2()),
        )

    # -- many configurations in one call ---------------------------------------------------
    def collisions(self, Q: np.ndarray, margin: float | None = None) -> np.ndarray:
        """Collision flag of each row of ``Q`` (shape (M,)), one batched call; ``margin``:
        the security margin of this call (m; default the checker's own)."""
        Q = np.atleast_2d(Q)
        if len(Q) == 0:
            return np.zeros(0, dtype=bool)
        pool = self.pool if margin is None else self.pool_for(margin)
        start = time.perf_counter()
        # small batches on one thread: OpenMP's start-up and busy-waiting cost more than the
        # checks (measured 11 µs/check on 1 thread against 50–460 µs on 2 for batches of 32
        # on a loaded 2-core machine), and they steal the core of the device loop
        threads = min(self.threads, self.n_threads) if len(Q) >= PARALLEL_MIN else 1
        hits = pin.computeCollisionsInParallel(threads, pool, np.asfortranarray(Q.T), True)
        self.stats.seconds += time.perf_counter() - start
        self.stats.checks += len(Q)
        self.stats.batch_calls += 1
        return np.asarray(hits, dtype=bool)

    def valid(self, Q: np.ndarray) -> np.ndarray:
        """Validity (bounds and collisions) of each row of ``Q``."""
        return self.space.within_bounds(Q) & ~self.collisions(Q)
