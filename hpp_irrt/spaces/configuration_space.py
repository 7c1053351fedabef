"""The configuration space of a robot: bounds, sampling, Lie-group arithmetic and the metric.

Geometry
    Configurations are Pinocchio configuration vectors. Arithmetic goes through Pinocchio's
    Lie-group functions (``integrate``, ``difference``, ``interpolate``, ``normalize``) on
    the *steering model*: the robot model with its free-flyer root written as R³ × SO(3)
    (a ``Translation`` joint then a ``Spherical`` joint) and its planar root as R² × SO(2)
    (``PX``, ``PY``, ``RUBZ``). The configuration layout is unchanged — ``[x y z qx qy qz qw]``
    and ``[x y cos θ sin θ]`` — but a straight line (geodesic) translates the origin along a
    segment while the orientation rotates about a fixed axis, which is what a user expects
    of a rigid part being taken out of a car and what the metric below measures exactly.
    Tangent vectors are ``(Δp expressed in the world frame, ω expressed in the body frame)``.

Natural metric
    The space carries one :class:`~hpp_irrt.spaces.distances.WeightedDistance` (``metric``):
    ``d² = ‖Δp‖² + w² θ²``, ``w`` the *rotation weight* in metres per radian (default: the
    radius of the robot). It measures sizes and tolerances (device jumps, sampling spreads,
    path lengths of straight local paths). The distance planners rank nodes with is a
    separate, pluggable part of the problem (:mod:`hpp_irrt.spaces.distances`).

Batches
    Many configurations are processed in one C++ call by replicating the steering model:
    a Pinocchio model made of K independent copies of the robot's joints has the
    configuration vector ``[q_1, …, q_K]``, so one ``pin.integrate`` on it integrates K
    configurations exactly. Only the nearest-neighbour search, which must compare a query
    with every tree node, evaluates the same metric in numpy (``distances``); it is tested
    against Pinocchio's ``difference``.

Sampling
    Uniform in the translation bounds, uniform (Haar) on rotations: a standard normal
    vector in R⁴ (or R² for SO(2)) projected on the group by ``pin.normalize``. It uses the
    caller's ``numpy.random.Generator`` rather than ``pin.randomConfiguration``, whose C
    ``rand()`` state is global to the process.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..errors import ConfigurationError, ProblemError
from .distances import WeightedDistance

log = logging.getLogger(__name__)

#: Quaternions whose norm is within this tolerance of 1 are normalised silently (rounding
#: in hand-written files); farther from 1 they are refused.
QUATERNION_TOLERANCE = 1e-3

#: Largest number of configurations processed by one batched Pinocchio call (bigger
#: batches are split): the replicated models stay small. Building a replicated model costs
#: time quadratic in its copies (measured: 256 copies 17–24 ms, 1024 150–170 ms, 2048
#: 0.73–0.84 s), paid inside the first solve that needs it; the calls are linear.
MAX_BATCH = 256


@dataclass(frozen=True)
class _Block:
    """A slice of the configuration vector and its geometry."""

    kind: str  # "vector" (translations, bounded angles), "so3" (quaternion), "so2" (cos, sin)
    iq: int
    nq: int
    iv: int
    nv: int
    rotational: bool  # tangent coordinates weighted by the rotation weight


def _joint_blocks(joint: pin.JointModel) -> list[tuple[str, int, int, bool]]:
    """(kind, nq, nv, rotational) pieces of one joint, in configuration order."""
    name = joint.shortname()
    if name == "JointModelFreeFlyer":
        return [("vector", 3, 3, False), ("so3", 4, 3, True)]
    if name == "JointModelPlanar":
        return [("vector", 2, 2, False), ("so2", 2, 1, True)]
    if name == "JointModelSpherical":
        return [("so3", 4, 3, True)]
    if name.startswith("JointModelRUB") or "Unbounded" in name:
        return [("so2", 2, 1, True)]
    if name.startswith("JointModelRevolute") or name.startswith("JointModelR"):
        return [("vector", joint.nq, joint.nv, True)]
    if name == "JointModelComposite":
        return [piece for sub in joint.extract().joints for piece in _joint_blocks(sub)]
    if name.startswith("JointModelP") or name == "JointModelTranslation":
        return [("vector", joint.nq, joint.nv, False)]
    raise ConfigurationError(f"joint type {name} is not supported by the configuration space")


def _steering_joints(joint: pin.JointModel) -> list[pin.JointModel]:
    """The joint written as a product of vector spaces and rotation groups."""
    name = joint.shortname()
    if name == "JointModelFreeFlyer":
        return [pin.JointModelTranslation(), pin.JointModelSpherical()]
    if name == "JointModelPlanar":
        return [pin.JointModelPX(), pin.JointModelPY(), pin.JointModelRUBZ()]
    return [joint]


def _replicate(model: pin.Model, copies: int) -> pin.Model:
    """A model made of ``copies`` independent copies of ``model``'s joints (steering form)."""
    batch = pin.Model()
    for k in range(copies):
        mapping = {0: 0}
        for j in range(1, model.njoints):
            parent = mapping[model.parents[j]]
            placement = model.jointPlacements[j]
            for i, joint in enumerate(_steering_joints(model.joints[j])):
                parent = batch.addJoint(
                    parent,
                    joint,
                    placement if i == 0 else pin.SE3.Identity(),
                    f"{k}/{model.names[j]}/{i}",
                )
            mapping[j] = parent
    return batch


class ConfigurationSpace:
    """Bounds, sampling and Lie-group arithmetic of a Pinocchio model, and its natural metric.

    Args:
        model: the robot's kinematic model.
        lower, upper: bounds (nq values) of the vector coordinates; the entries of rotation
            coordinates (quaternions, (cos, sin) pairs) are ignored.
        rotation_weight: ``w`` of the metric, metres per radian.
        lever_arms: per tangent coordinate, the largest distance (m) from the joint's axis to
            a point of the robot it moves (1 for translations; see
            :mod:`hpp_irrt.steering.point_speed`); sets :attr:`point_speed`.
    """

    def __init__(
        self,
        model: pin.Model,
        lower: np.ndarray,
        upper: np.ndarray,
        rotation_weight: float,
        lever_arms: np.ndarray | None = None,
    ) -> None:
        self.model = model
        self.nq, self.nv = model.nq, model.nv
        lower = np.asarray(lower, dtype=float).copy()
        upper = np.asarray(upper, dtype=float).copy()
        if lower.shape != (self.nq,) or upper.shape != (self.nq,):
            raise ProblemError(
                f"bounds must have {self.nq} values, got {lower.shape}, {upper.shape}"
            )
        self.blocks: list[_Block] = []
        iq = iv = 0
        for j in range(1, model.njoints):
            for kind, nq, nv, rotational in _joint_blocks(model.joints[j]):
                self.blocks.append(_Block(kind, iq, nq, iv, nv, rotational))
                iq, iv = iq + nq, iv + nv
        #: the space's natural metric (see the module docstring)
        self.metric = WeightedDistance(self, rotation_weight)
        self.rotation_weight = self.metric.rotation_weight
        self.tangent_weights = self.metric.tangent_weights
        #: coordinates that are plain numbers (translations, bounded angles), not rotations
        self.vector_mask = self.metric.vector_mask
        for i in np.flatnonzero(self.vector_mask):
            if not (np.isfinite(lower[i]) and np.isfinite(upper[i])):
                raise ProblemError(
                    f"bound of coordinate {i} is not finite: [{lower[i]}, {upper[i]}]"
                )
            if lower[i] > upper[i]:
                raise ProblemError(
                    f"inverted bounds on coordinate {i}: lower {lower[i]} > upper {upper[i]}"
                )
        lower[~self.vector_mask], upper[~self.vector_mask] = -1.0, 1.0
        self.lower, self.upper = lower, upper
        self._so3 = [b for b in self.blocks if b.kind == "so3"]
        self._so2 = [b for b in self.blocks if b.kind == "so2"]
        #: ``κ``: bound on the speed of any robot point per metre of natural-metric motion
        #: (NaN without lever arms: certified validation then refuses to run)
        self.point_speed = (
            float("nan") if lever_arms is None else self._point_speed(np.asarray(lever_arms))
        )
        #: lever arm (m) of each tangent coordinate (NaN when not given)
        self.lever_arms = (
            np.full(self.nv, np.nan) if lever_arms is None else np.asarray(lever_arms, float)
        )
        self._steer = _replicate(model, 1)
        self._batches: dict[int, tuple[pin.Model, np.ndarray]] = {}

    def require_planar_root(self, what: str) -> None:
        """Raise unless the only joint is a planar root ``[x, y, cos θ, sin θ]``."""
        if [b.kind for b in self.blocks] != ["vector", "so2"] or self.nq != 4:
            raise ProblemError(
                f"{what} needs a planar root joint (x, y, θ) and no other joint; this space "
                f"has blocks {[b.kind for b in self.blocks]}"
            )

    def _point_speed(self, arms: np.ndarray) -> float:
        """``κ = √(Σ_b (c_b / w_b)²)`` over the joint blocks (Cauchy–Schwarz on
        ``Σ_b c_b·‖v_b‖``): rotation groups move points by at most ``arm·‖ω‖``, independent
        angles add up (``Σ c_i·|v_i| ≤ ‖c‖·‖v_b‖``), translations by ``‖v_b‖``."""
        if arms.shape != (self.nv,):
            raise ProblemError(f"lever_arms must have {self.nv} values, got {arms.shape}")
        total = 0.0
        for b in self.blocks:
            if b.rotational:
                block = arms[b.iv : b.iv + b.nv]
                arm = float(np.max(block)) if b.kind != "vector" else float(np.linalg.norm(block))
                total += (arm / self.rotation_weight) ** 2
            else:
                total += 1.0
        return float(np.sqrt(total))

    # -- single configurations -------------------------------------------------------------
    def neutral(self) -> np.ndarray:
        return pin.neutral(self._steer)

    def integrate(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """``q ⊕ v``: the configuration reached from ``q`` along the tangent vector ``v``."""
        return pin.integrate(self._steer, q, v)

    def difference(self, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
        """``q1 ⊖ q0``: the tangent vector at ``q0`` that leads to ``q1``."""
        return pin.difference(self._steer, q0, q1)

    def interpolate(self, q0: np.ndarray, q1: np.ndarray, t: float) -> np.ndarray:
        """The point at fraction ``t`` of the geodesic from ``q0`` to ``q1``."""
        return pin.interpolate(self._steer, q0, q1, float(t))

    def norm(self, v: np.ndarray) -> float:
        """Natural-metric norm of a tangent vector (metres)."""
        return float(np.linalg.norm(self.tangent_weights * v))

    def distance(self, q0: np.ndarray, q1: np.ndarray) -> float:
        """Natural-metric distance (metres) between two configurations."""
        return self.metric(q0, q1)

    # -- many configurations in one call ---------------------------------------------------
    def _batch(self, n: int) -> tuple[pin.Model, np.ndarray]:
        if n > MAX_BATCH:
            raise ValueError(f"batches hold at most {MAX_BATCH} configurations, got {n}")
        capacity = 64
        while capacity < n:
            capacity *= 2
        if capacity not in self._batches:
            model = _replicate(self.model, capacity)
            self._batches[capacity] = (model, pin.neutral(model))
        return self._batches[capacity]

    def differences(self, Q0: np.ndarray, Q1: np.ndarray) -> np.ndarray:
        """Row-wise ``Q1[i] ⊖ Q0[i]`` (shape (M, nv)), one Pinocchio call per ``MAX_BATCH`` rows."""
        Q0, Q1 = np.atleast_2d(Q0), np.atleast_2d(Q1)
        m = len(Q0)
        if m == 0:
            return np.zeros((0, self.nv))
        if m > MAX_BATCH:
            return np.concatenate(
                [
                    self.differences(Q0[a : a + MAX_BATCH], Q1[a : a + MAX_BATCH])
                    for a in range(0, m, MAX_BATCH)
                ]
            )
        model, neutral = self._batch(m)
        a, b = neutral.copy(), neutral.copy()
        a[: m * self.nq], b[: m * self.nq] = Q0.ravel(), Q1.ravel()
        return pin.difference(model, a, b)[: m * self.nv].reshape(m, self.nv)

    def integrates(self, Q: np.ndarray, V: np.ndarray) -> np.ndarray:
        """Row-wise ``Q[i] ⊕ V[i]`` (shape (M, nq)), one Pinocchio call per ``MAX_BATCH`` rows."""
        Q, V = np.atleast_2d(Q), np.atleast_2d(V)
        m = len(Q)
        if m == 0:
            return np.zeros((0, self.nq))
        if m > MAX_BATCH:
            return np.concatenate(
                [
                    self.integrates(Q[a : a + MAX_BATCH], V[a : a + MAX_BATCH])
                    for a in range(0, m, MAX_BATCH)
                ]
            )
        model, neutral = self._batch(m)
        q = neutral.copy()
        q[: m * self.nq] = Q.ravel()
        v = np.zeros(model.nv)
        v[: m * self.nv] = V.ravel()
        return pin.integrate(model, q, v)[: m * self.nq].reshape(m, self.nq)

    def interpolates(self, Q0: np.ndarray, Q1: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Row-wise geodesic interpolation ``Q0[i] ⊕ t[i]·(Q1[i] ⊖ Q0[i])``."""
        V = self.differences(Q0, Q1)
        return self.integrates(Q0, np.asarray(t, dtype=float).reshape(-1, 1) * V)

    def along(self, Q0: np.ndarray, V: np.ndarray, edge: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Points ``Q0[edge[k]] ⊕ t[k]·V[edge[k]]``: samples along many edges at once."""
        return self.integrates(Q0[edge], t.reshape(-1, 1) * V[edge])

    def weighted_norms(self, V: np.ndarray) -> np.ndarray:
        """Natural-metric norms of the rows of ``V`` (tangent vectors)."""
        return self.metric.norms(V)

    def distances(self, q: np.ndarray, Q: np.ndarray) -> np.ndarray:
        """Natural-metric distances from ``q`` to every row of ``Q``."""
        return self.metric.to_many(q, Q)

    # -- sampling and checks ---------------------------------------------------------------
    def sample(self, rng: np.random.Generator, n: int = 1) -> np.ndarray:
        """``n`` configurations uniform in the bounds (Haar on rotations), shape (n, nq)."""
        Q = np.empty((n, self.nq))
        m = self.vector_mask
        Q[:, m] = rng.uniform(self.lower[m], self.upper[m], size=(n, int(m.sum())))
        rotation = ~m
        if rotation.any():
            Q[:, rotation] = rng.standard_normal((n, int(rotation.sum())))
            for a in range(0, n, MAX_BATCH):
                rows = Q[a : a + MAX_BATCH]
                model, neutral = self._batch(len(rows))
                q = neutral.copy()
                q[: rows.size] = rows.ravel()
                Q[a : a + MAX_BATCH] = pin.normalize(model, q)[: rows.size].reshape(rows.shape)
        return Q

    def within_bounds(self, Q: np.ndarray) -> np.ndarray:
        """Whether each configuration's vector coordinates lie inside the bounds."""
        Q = np.atleast_2d(Q)
        m = self.vector_mask
        return np.all((Q[:, m] >= self.lower[m]) & (Q[:, m] <= self.upper[m]), axis=1)

    def check(self, q: np.ndarray | list[float], what: str = "configuration") -> np.ndarray:
        """Validate a configuration given by a user and return it (normalised).

        Raises :class:`ConfigurationError` for a wrong size, NaN/inf, a rotation part that is
        not close to unit norm, or coordinates out of bounds. Quaternions within
        ``QUATERNION_TOLERANCE`` of unit norm are normalised (hand-written values such as
        0.7071 are not exactly unit); farther from 1 they are refused, since they are more
        likely a mistake (wrong order, missing component) than rounding.
        """
        q = np.asarray(q, dtype=float).ravel()
        if q.shape != (self.nq,):
            raise ConfigurationError(
                f"{what}: expected {self.nq} values, got {q.size}: {q.tolist()}"
            )
        if not np.all(np.isfinite(q)):
            raise ConfigurationError(f"{what}: contains NaN or inf: {q.tolist()}")
        for b in self._so3 + self._so2:
            part = q[b.iq : b.iq + b.nq]
            norm = float(np.linalg.norm(part))
            if abs(norm - 1.0) > QUATERNION_TOLERANCE:
                name = "quaternion" if b.kind == "so3" else "(cos θ, sin θ) pair"
                raise ConfigurationError(
                    f"{what}: {name} {part.tolist()} (coordinates {b.iq}..{b.iq + b.nq - 1}) has "
                    f"norm {norm:.6g}, not 1; refusing to guess the intended rotation"
                )
        q = pin.normalize(self._steer, q)
        bad = np.flatnonzero(self.vector_mask & ((q < self.lower) | (q > self.upper)))
        if bad.size:
            i = int(bad[0])
            raise ConfigurationError(
                f"{what}: coordinate {i} = {q[i]:.6g} is out of bounds "
                f"[{self.lower[i]:.6g}, {self.upper[i]:.6g}]"
            )
        return q
