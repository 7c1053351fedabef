"""The character's position space (x, y) for the interactive planner, and where a target lands.

Algorithm 3 plans the character's *position*, ignoring its orientation (paper §4.2, step 1).
:func:`position_problem` turns a planar problem (the character's bounding box, x y θ) into
a ``translation2d`` problem with the same scene and bounds whose robot is the vertical
cylinder enclosing the box at every heading: radius the box's horizontal radius about its
root (``Problem.radius``) plus ``clearance``, same height. A position free for the cylinder
is free for the box at any heading, so a straight 2-D path can always be walked by the box,
turning in place at its corners — the fallback of the Bézier optimiser.

:class:`TargetResolver` says where the character should go for a user's target:

- a target outside the bounds is clamped into them;
- a target in collision (inside furniture, in a wall) is moved to the **nearest
  collision-free position** of the cylinder. Two candidates, the nearer wins: (a) Coal's
  signed distance of each penetrating pair gives the shortest translation separating it
  (EPA's penetration vector — for one convex obstacle and a translating robot this *is* the
  projection onto free space), kept if it lands in free space; (b) the nearest free cell of
  a grid of the bounds (``step`` apart, checked once in one batched call; a Euclidean
  distance transform maps every cell to its nearest free one), refined by bisection on the
  segment from the target to the boundary of free space (``tolerance``). (b) is within
  about a cell of the true nearest position wherever (a) fails (between a table and its
  chairs, in a wall corner);
- the position found may still be unreachable (a closed room): the planner then walks to
  the tree node nearest to it (:class:`~hpp_irrt.planners.target_irrt.TargetIRRT`).
"""

from __future__ import annotations

import hashlib
import logging
import os
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..errors import ConfigurationError, ProblemError
from ..model import load_robot
from ..problem import Problem
from ..resources import cache_dir

log = logging.getLogger(__name__)


def robot_height(problem: Problem) -> tuple[float, float]:
    """Lowest and highest z (m) of the robot's collision geometry about its root."""
    robot = problem.robot
    data = robot.model.createData()
    gdata = robot.collision_model.createData()
    pin.updateGeometryPlacements(
        robot.model, data, robot.collision_model, gdata, pin.neutral(robot.model)
    )
    low, high = np.inf, -np.inf
    for i, obj in enumerate(robot.collision_model.geometryObjects):
        obj.geometry.computeLocalAABB()
        box = obj.geometry.aabb_local
        corners = np.array(np.meshgrid(*zip(box.min_, box.max_, strict=True))).T.reshape(-1, 3)
        z = (corners @ gdata.oMg[i].rotation.T + gdata.oMg[i].translation)[:, 2]
        low, high = min(low, float(z.min())), max(high, float(z.max()))
    return low, high


def _cylinder_urdf(radius: float, low: float, high: float) -> str:
    return f"""<?xml version="1.0"?>
<!-- The cylinder enclosing a planar character at every heading (made by hpp-irrt's
     position_problem): radius {radius:.6f} m, z from {low:.6f} to {high:.6f} m. -->
<robot name="character_position">
  <link name="character_position">
    <visual>
      <origin xyz="0 0 {0.5 * (low + high):.6f}"/>
      <geometry><cylinder radius="{radius:.6f}" length="{high - low:.6f}"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 {0.5 * (low + high):.6f}"/>
      <geometry><cylinder radius="{radius:.6f}" length="{high - low:.6f}"/></geometry>
    </collision>
  </link>
</robot>
"""


def position_problem(
    problem: Problem, resolution: float = 0.04, clearance: float = 0.001
) -> Problem:
    """The ``translation2d`` problem of the character's position (module docstring).

    Args:
        problem: a planar problem (the character's bounding box).
        resolution: validation resolution of the 2-D planner (m; coarser than the box's:
            its edges are walked only where the box's Bézier curves fail).
        clearance: added to the enclosing radius (m).

    Raises:
        ProblemError: not a planar problem; ConfigurationError: the cylinder collides at the
            start (naming the pair) although the box may not.
    """
    if problem.root_joint != "planar":
        raise ProblemError(
            f"{problem.name}: the interactive locomotion planner walks a character's bounding "
            f"box (a 'planar' root: x, y, θ); this problem's root is {problem.root_joint!r} "
            "(use the planar problem of the scene, e.g. 'apartment' rather than 'apartment_2d')"
        )
    radius = float(problem.radius) + float(clearance)
    low, high = robot_height(problem)
    text = _cylinder_urdf(radius, low, high)
    digest = hashlib.sha1(text.encode()).hexdigest()[:12]
    path = cache_dir() / "robots" / f"position_{digest}.urdf"
    if not path.is_file():  # written whole under another name, then renamed (atomic)
        path.parent.mkdir(parents=True, exist_ok=True)
        partial = path.parent / f".{path.name}.{os.getpid()}"
        partial.write_text(text)
        os.replace(partial, path)
    robot = load_robot(path, "translation2d")
    try:
        return Problem(
            robot,
            problem.scene,
            problem.space.lower[:2],
            problem.space.upper[:2],
            problem.q_start[:2],
            None,
            name=f"{problem.name} (position)",
            description=f"the position (x, y) of {problem.name}'s character, enclosing cylinder",
            resolution=resolution,
            extend_step=problem.extend_step,
            # certified by its margin ½·resolution (20 mm at 4 cm): the way keeps that much
            # room around the cylinder, which the box's Bézier curves use to turn
            validation="discretized",
        )
    except ConfigurationError as exc:
        raise ConfigurationError(
            f"{problem.name}: the character's start {np.round(problem.q_start[:2], 4).tolist()} "
            f"leaves no room to turn: the cylinder of radius {radius:.3f} m enclosing its box "
            f"at every heading collides there ({exc}); start it farther from the obstacles"
        ) from exc


@dataclass(frozen=True)
class ResolvedTarget:
    """Where the character goes for a user's target.

    Attributes:
        target: the user's target (as read, clamped to the bounds).
        goal: the collision-free position the planner aims at.
        status: ``"free"``, ``"out of bounds"`` (clamped), ``"in collision"`` (projected),
            or ``"no free position"`` (nothing free within the search radius: goal = None).
        obstacle: the obstacle the target was in, if any.
        raw: the target as read.
    """

    target: np.ndarray
    goal: np.ndarray | None
    status: str
    obstacle: str = ""
    raw: np.ndarray | None = None

    @property
    def moved(self) -> float:
        """Distance (m) from the target to the goal (0 when the target is free)."""
        return 0.0 if self.goal is None else float(np.linalg.norm(self.goal - self.target))


def _clamp(problem: Problem, xy: np.ndarray, inset: float) -> np.ndarray:
    lower, upper = problem.space.lower[:2] + inset, problem.space.upper[:2] - inset
    return np.clip(xy, lower, upper)


def _pushes(problem: Problem, q: np.ndarray, margin: float) -> list[np.ndarray]:
    """One candidate per pair closer than ``margin`` at ``q``: ``q`` moved out of that pair
    along its penetration vector (or away from it when only within the margin)."""
    c = problem.checker
    pin.computeDistances(c.model, c.data, c.geometry_model, c.geometry_data, q)
    out = []
    for result in c.geometry_data.distanceResults:
        depth = margin - result.min_distance
        if depth > 0:
            out.append(_clamp(problem, q - np.asarray(result.normal)[:2] * depth, margin))
    return out


class TargetResolver:
    """Resolves users' targets into goals on a position problem (module docstring).

    Args:
        problem: the position problem (:func:`position_problem`).
        step: cell size (m) of the free-space grid, built by :meth:`prepare` or on the
            first target in collision (one batched collision call over the bounds: ~0.3 s
            for the 10 m × 8 m flat).
        tolerance: the goal is within ``tolerance`` (m) of the boundary of free space along
            the segment from the target.
    """

    def __init__(self, problem: Problem, step: float = 0.05, tolerance: float = 1e-3) -> None:
        if problem.root_joint != "translation2d":
            raise ProblemError(f"{problem.name}: targets are resolved in a position problem")
        self.problem, self.step, self.tolerance = problem, float(step), float(tolerance)
        self._grid: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self._last: ResolvedTarget | None = None

    def prepare(self) -> None:
        """Build the free-space grid now (rather than at the first target in collision)."""
        self._cells()

    def _cells(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Cell centres along x and y, and for each cell the indices of the nearest free one."""
        if self._grid is None:
            from scipy.ndimage import distance_transform_edt

            lower, upper = self.problem.space.lower[:2], self.problem.space.upper[:2]
            xs = np.arange(lower[0] + 0.5 * self.step, upper[0], self.step)
            ys = np.arange(lower[1] + 0.5 * self.step, upper[1], self.step)
            X, Y = np.meshgrid(xs, ys, indexing="ij")
            free = self.problem.checker.valid(np.column_stack([X.ravel(), Y.ravel()]))
            free = free.reshape(X.shape)
            if free.any():
                _, nearest = distance_transform_edt(~free, return_indices=True)
            else:
                nearest = None
            self._grid = (xs, ys, nearest)
            log.info(
                "%s: free-space grid %d x %d cells of %.0f mm, %.0f %% free",
                self.problem.name,
                xs.size,
                ys.size,
                1e3 * self.step,
                100 * free.mean(),
            )
        return self._grid

    def _grid_candidate(self, xy: np.ndarray) -> np.ndarray | None:
        xs, ys, nearest = self._cells()
        if nearest is None:
            return None
        i = int(np.clip(np.rint((xy[0] - xs[0]) / self.step), 0, xs.size - 1))
        j = int(np.clip(np.rint((xy[1] - ys[0]) / self.step), 0, ys.size - 1))
        return np.array([xs[nearest[0, i, j]], ys[nearest[1, i, j]]])

    def _boundary(self, inside: np.ndarray, outside: np.ndarray) -> np.ndarray:
        """The free point nearest to ``inside`` on the segment to the free ``outside``."""
        a, b = inside, outside
        valid = self.problem.checker.is_valid
        while np.linalg.norm(b - a) > self.tolerance:
            m = 0.5 * (a + b)
            if valid(m):
                b = m
            else:
                a = m
        return b

    def resolve(self, xy: np.ndarray) -> ResolvedTarget:
        """Where the character goes for the target ``xy`` (the last answer is reused for the
        same target)."""
        raw = np.asarray(xy, dtype=float).reshape(-1)[:2]
        last = self._last
        if last is not None and np.array_equal(last.raw, raw):
            return last
        problem = self.problem
        clamped = _clamp(problem, raw, 0.0)
        status = "free" if np.array_equal(clamped, raw) else "out of bounds"
        checker = problem.checker
        if checker.is_valid(clamped):
            self._last = ResolvedTarget(clamped, clamped.copy(), status, raw=raw)
            return self._last
        pairs = checker.colliding_pairs(clamped)
        obstacle = pairs[0][1] if pairs else "(closer than the security margin)"
        margin = checker.security_margin + 1e-3
        candidates = [c for c in _pushes(problem, clamped, margin) if checker.is_valid(c)]
        cell = self._grid_candidate(clamped)
        if cell is not None:
            candidates.append(self._boundary(clamped, cell))
        if not candidates:
            self._last = ResolvedTarget(clamped, None, "no free position", obstacle, raw=raw)
        else:
            goal = min(candidates, key=lambda c: float(np.linalg.norm(c - clamped)))
            self._last = ResolvedTarget(clamped, goal, "in collision", obstacle, raw=raw)
        return self._last
