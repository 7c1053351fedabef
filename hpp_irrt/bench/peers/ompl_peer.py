"""OMPL on our problems: the state space from the root joint, a Pinocchio validity checker.

The OMPL problem is made *the same* as ours:

state space
    ``freeflyer`` → ``SE3StateSpace``, ``planar`` → ``SE2StateSpace``, ``translation2d`` →
    ``RealVectorStateSpace(2)``, with the problem's translation bounds. OMPL's SE(3) and
    SE(2) straight lines are ours (linear translation, slerp / shortest angle).
metric
    OMPL's compound distance is a weighted *sum* of the components' distances; the
    rotation component is weighted so that it counts ``w·θ`` (``w`` the problem's rotation
    weight; OMPL's SO(3) distance is θ/2): ``d = ‖Δp‖ + w·θ``, the L1 form of our
    ``√(‖Δp‖² + w²θ²)``. The extension range of planners that have one (``setRange``) is
    the problem's ``extend_step``.
resolution
    OMPL's discrete motion validator takes, on a compound space, the largest segment count
    of its components, each component's step being a *fraction of its own extent*. The
    fractions are set so that the translation step is ``resolution`` metres and the rotation
    step ``resolution / w`` radians — every component's step is the problem's resolution, in
    metric units.
validity
    In bounds, then one ``pinocchio.computeCollisions`` call (stop at the first collision)
    on *our* Pinocchio model and geometry model, with the problem's **security margin** set
    on every collision request, as :class:`hpp_irrt.validation.CollisionChecker` does.

Seeding: ``ompl.util.RNG.setSeed`` only works before OMPL's first random generator exists
(call :func:`seed_ompl` first thing in a fresh process), and OMPL replaces seed 0 by 1, so
run seed ``s`` uses OMPL seed ``s + 1``.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin

from ...problem import Problem

log = logging.getLogger(__name__)

_SEEDED = False


def available() -> tuple[bool, str]:
    """Whether the ``ompl`` Python bindings can be imported (and why not)."""
    try:
        import ompl.base  # noqa: F401
        import ompl.geometric  # noqa: F401
    except ImportError as exc:
        return False, f"ompl is not importable ({exc})"
    return True, ""


def version() -> str:
    from importlib.metadata import PackageNotFoundError
    from importlib.metadata import version as package_version

    try:
        return package_version("ompl")
    except PackageNotFoundError:
        return "unknown"


def seed_ompl(seed: int) -> None:
    """Seed OMPL's generators with ``seed + 1`` (once per process, before any planner)."""
    global _SEEDED
    import ompl.util as ou

    if _SEEDED:
        log.warning("OMPL was seeded already in this process: seed %d is ignored", seed)
        return
    ou.RNG.setSeed(int(seed) + 1)
    ou.setLogLevel(ou.LogLevel.LOG_WARN)
    _SEEDED = True


def planner_names() -> list[str]:
    """Names of OMPL's geometric planners (``ompl:NAME``)."""
    import ompl.base as ob
    import ompl.geometric as og

    names = []
    for name in dir(og):
        cls = getattr(og, name)
        if isinstance(cls, type) and issubclass(cls, ob.Planner) and cls is not ob.Planner:
            names.append(name)
    return sorted(names)


@dataclass
class OmplRun:
    """What one OMPL solve did (lengths are computed by the caller in our metric)."""

    solved: bool
    time: float
    iterations: int | None
    nodes: int
    collision_checks: int
    collision_seconds: float
    waypoints_before: np.ndarray | None
    waypoints: np.ndarray | None
    shortcut_time: float
    termination: str
    extra: dict[str, Any] = field(default_factory=dict)


class OmplProblem:
    """One of our problems as an OMPL ``SimpleSetup`` (see the module docstring).

    Args:
        problem: our problem (models, bounds, start, goal, resolution, margin).
        timed_checker: measure the time inside ``computeCollisions`` (costs two clock reads
            per check; off for campaigns).
    """

    def __init__(self, problem: Problem, timed_checker: bool = False) -> None:
        import ompl.base as ob
        import ompl.geometric as og

        self.problem = problem
        self.root_joint = problem.root_joint
        self.space = self._state_space(ob)
        self.setup = og.SimpleSetup(self.space)
        self.model = problem.robot.model
        self.geometry_model = problem.geometry_model
        self.data = self.model.createData()
        self.geometry_data = self.geometry_model.createData()
        for request in self.geometry_data.collisionRequests:
            request.security_margin = problem.security_margin
        self.checks = 0
        self.collision_seconds = 0.0
        self._q = np.zeros(problem.space.nq)
        self.setup.setStateValidityChecker(self._timed_valid if timed_checker else self._valid)
        self._set_resolution()
        self.setup.setStartAndGoalStates(self.state(problem.q_start), self.state(problem.q_goal))

    # -- state space -----------------------------------------------------------------------
    def _state_space(self, ob):
        p = self.problem
        w = p.rotation_weight
        dims = 3 if self.root_joint == "freeflyer" else 2
        bounds = ob.RealVectorBounds(dims)
        for i in range(dims):
            bounds.setLow(i, float(p.space.lower[i]))
            bounds.setHigh(i, float(p.space.upper[i]))
        if self.root_joint == "freeflyer":
            space = ob.SE3StateSpace()
            space.setBounds(bounds)
            space.setSubspaceWeight(1, 2.0 * w)  # SO(3) distance is θ/2
        elif self.root_joint == "planar":
            space = ob.SE2StateSpace()
            space.setBounds(bounds)
            space.setSubspaceWeight(1, w)
        elif self.root_joint == "translation2d":
            space = ob.RealVectorStateSpace(2)
            space.setBounds(bounds)
        else:  # pragma: no cover - the problem loader refuses other joints
            raise ValueError(f"OMPL adapter: root joint {self.root_joint!r} is not supported")
        return space

    def _set_resolution(self) -> None:
        res = self.problem.resolution
        si = self.setup.getSpaceInformation()
        if self.root_joint == "translation2d":
            si.setStateValidityCheckingResolution(res / self.space.getMaximumExtent())
            return
        translation, rotation = self.space.getSubspace(0), self.space.getSubspace(1)
        si.setStateValidityCheckingResolution(res / translation.getMaximumExtent())
        # rotation step res / w radians: SO(3) extent π/2 in units of θ/2, SO(2) extent π
        w = self.problem.rotation_weight
        half = 0.5 if self.root_joint == "freeflyer" else 1.0
        fraction = half * res / w / rotation.getMaximumExtent()
        rotation.setLongestValidSegmentFraction(fraction)

    def state(self, q: np.ndarray):
        """An OMPL state of the configuration ``q``."""
        s = self.space.allocState()
        self.write_state(s, q)
        return s

    def write_state(self, s, q: np.ndarray) -> None:
        if self.root_joint == "freeflyer":
            s.setXYZ(float(q[0]), float(q[1]), float(q[2]))
            r = s.rotation()
            r.x, r.y, r.z, r.w = (float(v) for v in q[3:7])
        elif self.root_joint == "planar":
            s.setX(float(q[0]))
            s.setY(float(q[1]))
            s.setYaw(math.atan2(float(q[3]), float(q[2])))
        else:
            s[0], s[1] = float(q[0]), float(q[1])

    def configuration(self, s, out: np.ndarray | None = None) -> np.ndarray:
        """Our configuration vector of an OMPL state."""
        q = np.empty(self.problem.space.nq) if out is None else out
        if self.root_joint == "freeflyer":
            r = s.rotation()
            q[0], q[1], q[2] = s.getX(), s.getY(), s.getZ()
            q[3], q[4], q[5], q[6] = r.x, r.y, r.z, r.w
        elif self.root_joint == "planar":
            yaw = s.getYaw()
            q[0], q[1], q[2], q[3] = s.getX(), s.getY(), math.cos(yaw), math.sin(yaw)
        else:
            q[0], q[1] = s[0], s[1]
        return q

    # -- validity --------------------------------------------------------------------------
    def _valid(self, s) -> bool:
        self.checks += 1
        if not self.space.satisfiesBounds(s):
            return False
        q = self.configuration(s, self._q)
        return not pin.computeCollisions(
            self.model, self.data, self.geometry_model, self.geometry_data, q, True
        )

    def _timed_valid(self, s) -> bool:
        self.checks += 1
        if not self.space.satisfiesBounds(s):
            return False
        q = self.configuration(s, self._q)
        start = time.perf_counter()
        hit = pin.computeCollisions(
            self.model, self.data, self.geometry_model, self.geometry_data, q, True
        )
        self.collision_seconds += time.perf_counter() - start
        return not hit

    # -- solving ---------------------------------------------------------------------------
    def make_planner(self, name: str):
        import ompl.geometric as og

        cls = getattr(og, name, None)
        if cls is None or name not in planner_names():
            raise ValueError(f"unknown OMPL planner {name!r}; known: {', '.join(planner_names())}")
        planner = cls(self.setup.getSpaceInformation())
        if hasattr(planner, "setRange"):
            planner.setRange(self.problem.extend_step)
        return planner

    def path_configurations(self, path) -> np.ndarray:
        return np.array([self.configuration(path.getState(i)) for i in range(path.getStateCount())])

    def solve(
        self,
        planner_name: str,
        time_limit: float,
        iteration_limit: int | None = None,
        simplify: bool = True,
    ) -> OmplRun:
        """Solve once with ``planner_name``; simplify the path with OMPL's simplifier."""
        import ompl.base as ob

        planner = self.make_planner(planner_name)
        self.setup.clear()  # forget a previous solve's solution
        self.setup.setPlanner(planner)
        self.setup.setup()
        iterations = [0]
        if iteration_limit is not None:
            deadline = time.perf_counter() + time_limit

            def stop() -> bool:
                iterations[0] += 1
                return iterations[0] > iteration_limit or time.perf_counter() >= deadline

            condition = ob.PlannerTerminationCondition(stop)
        self.checks, self.collision_seconds = 0, 0.0
        start = time.perf_counter()
        if iteration_limit is not None:
            status = self.setup.solve(condition)
        else:
            status = self.setup.solve(float(time_limit))
        elapsed = time.perf_counter() - start
        checks, seconds = self.checks, self.collision_seconds
        solved = bool(self.setup.haveExactSolutionPath())
        data = ob.PlannerData(self.setup.getSpaceInformation())
        self.setup.getPlannerData(data)
        before = after = None
        spent = 0.0
        if solved:
            before = self.path_configurations(self.setup.getSolutionPath())
            if simplify:
                t0 = time.perf_counter()
                self.setup.simplifySolution()
                spent = time.perf_counter() - t0
            after = self.path_configurations(self.setup.getSolutionPath())
        return OmplRun(
            solved=solved,
            time=elapsed,
            iterations=min(iterations[0], iteration_limit) if iteration_limit else None,
            nodes=int(data.numVertices()),
            collision_checks=checks,
            collision_seconds=seconds,
            waypoints_before=before,
            waypoints=after,
            shortcut_time=spent,
            termination="solved" if solved else str(status),
            extra={"ompl_status": str(status), "simplification_checks": self.checks - checks},
        )
