"""Planning problems: robot, scene, bounds and parts; queries; the TOML files describing them.

A :class:`Problem` is HPP's ``Problem``: the configuration space of a robot among
obstacles and the parts planners use — the validity checker, the steering method (local
paths), the distance and the path validation. It is reusable across queries. A
:class:`Query` is a start and an optional goal (goal-less planners, such as the interactive
locomotion planner, track a moving target instead); ``Problem.make_query`` checks one
(inside the bounds and collision free). A problem file's ``[start]`` / ``[goal]`` give the
problem's default query, ``problem.query``.

Problem files (``scenes/problems/<name>.toml``; a user's own file is loaded the same way)::

    name = "hole"
    [robot]
    urdf = "../../robots/cube/cube.urdf"   # relative to the file, absolute, or package://
    root_joint = "freeflyer"               # freeflyer | planar | translation2d
    # rotation_weight = 0.17               # metres per radian (default: the robot's radius)
    [scene]
    urdfs = []                             # obstacle URDFs (fixed links)
    generator = "wall_with_hole"           # optional named generator (scene_generators)
    [scene.parameters]
    hole_size = 0.34
    [bounds]                               # bounds of the root translation, metres
    lower = [-1, -1, -1]
    upper = [1, 1, 1]
    [start]                                # {xyz, rpy} | {xy, theta} | {xy} | {q}
    xyz = [-0.7, 0.5, 0.5]
    [goal]
    xyz = [0.7, -0.5, -0.5]
    [planner]                              # optional defaults
    resolution = 0.01
    extend_step = 0.2
    validation = "continuous"              # continuous (certified, no margin) | discretized
    # security_margin = 0.0                # m; default 0 (continuous) or the certified margin
    steering = "straight"                  # straight | bezier (planar roots)
    distance = "weighted"                  # weighted | forward (planar roots)
    # [planner.bezier] max_curvature = 1.33     (1/m)
    # [planner.forward] rotation_weight = 1.5, backward = 3.0, lateral = 5.0
    [guide]                                # optional path for a simulated user
    waypoints = [{xyz = [-0.7, 0.5, 0.5]}, {xyz = [0.7, -0.5, -0.5]}]
    # scale = 1.1                          # interaction scale (default √(2·radius·diagonal));
    # speed = 0.2                          # simulated user overrides, absolute (scale.py)
"""

from __future__ import annotations

import hashlib
import logging
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from .errors import ConfigurationError, HppIrrtError, ProblemError
from .model import ROOT_JOINTS, RobotModel, Scene, build_collision_model, load_robot, load_scene
from .resources import cache_dir, package_dirs, problems_dir
from .scale import GuideOptions, problem_scale
from .spaces.configuration_space import ConfigurationSpace
from .spaces.distances import Distance, make_distance
from .steering import SteeringMethod, make_steering
from .steering.point_speed import lever_arms
from .validation.base import PathValidation
from .validation.collision import CollisionChecker
from .validation.continuous import ContinuousOptions, ContinuousPathValidation
from .validation.discretized import DiscretizedPathValidation, certified_margin

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

log = logging.getLogger(__name__)

_TRANSLATION_DIMS = {"freeflyer": 3, "planar": 2, "translation2d": 2}

#: path validations by name (``[planner] validation``)
VALIDATIONS = {
    "continuous": ContinuousPathValidation,
    "discretized": DiscretizedPathValidation,
}


@dataclass(frozen=True)
class Query:
    """A start configuration and an optional goal (``None``: goal-less planning)."""

    start: np.ndarray
    goal: np.ndarray | None = None


class Problem:
    """A robot among obstacles, with the parts planners use, and a default query.

    Args:
        robot: the robot model.
        scene: the obstacles.
        lower, upper: bounds of the root joint's translation (3 values for a free flyer,
            2 for planar and translation2d), metres.
        start, goal: the default query (validated: size, NaN, unit rotations, bounds,
            collisions); ``goal=None`` for goal-less planning.
        name: a name for reports.
        resolution: validation resolution, natural-metric metres.
        extend_step: RRT extension length ε, metric units.
        rotation_weight: metres per radian in the natural metric (default: the robot's
            radius).
        validation: ``"continuous"`` (default: edges certified collision free without a
            margin, :class:`~hpp_irrt.validation.ContinuousPathValidation`) or
            ``"discretized"`` (samples every ``resolution``, certified by the checker's
            security margin, :class:`~hpp_irrt.validation.DiscretizedPathValidation`).
        validation_options: options of the continuous validation
            (:class:`~hpp_irrt.validation.ContinuousOptions` fields, e.g. ``{"verdicts":
            "gallop"}``, which replays records made before the dichotomy verdicts).
        security_margin: collision margin (m), honoured by every check; ``None`` means 0 with
            continuous validation and :func:`certified_margin` with discretized validation
            (which makes its edges collision free between samples too; 0 leaves them
            uncertified).
        steering: ``"straight"`` | ``"bezier"``, or a dict ``{"kind": ..., options}``.
        distance: ``"weighted"`` (the natural metric) | ``"forward"``, or a dict.
        guide: optional waypoints (N, nq) a simulated user follows (may collide).
        guide_options: the interaction scale and simulated-user overrides (the ``[guide]``
            table, :class:`~hpp_irrt.scale.GuideOptions`).
        reference: optional known collision-free waypoints (proof of solvability).
        source: the problem file, if any.
        parameters: the scene generator's parameters, if any.
    """

    def __init__(
        self,
        robot: RobotModel,
        scene: Scene,
        lower: np.ndarray | list[float],
        upper: np.ndarray | list[float],
        start: np.ndarray | list[float],
        goal: np.ndarray | list[float] | None,
        *,
        name: str = "problem",
        description: str = "",
        resolution: float = 0.01,
        extend_step: float = 0.2,
        rotation_weight: float | None = None,
        security_margin: float | None = None,
        validation: str = "continuous",
        validation_options: dict[str, Any] | None = None,
        steering: str | dict[str, Any] = "straight",
        distance: str | dict[str, Any] = "weighted",
        guide: np.ndarray | None = None,
        guide_options: GuideOptions | None = None,
        reference: np.ndarray | None = None,
        source: Path | None = None,
        parameters: dict[str, Any] | None = None,
    ) -> None:
        self.robot, self.scene = robot, scene
        self.name, self.description = name, description
        self.source = source
        self.parameters = dict(parameters or {})
        if not (np.isfinite(resolution) and resolution > 0):
            raise ProblemError(f"{name}: resolution must be > 0, got {resolution}")
        if not (np.isfinite(extend_step) and extend_step > 0):
            raise ProblemError(f"{name}: extend_step must be > 0, got {extend_step}")
        self.resolution, self.extend_step = float(resolution), float(extend_step)
        self.radius = robot.radius(horizontal=robot.root_joint != "freeflyer")
        self.rotation_weight = float(rotation_weight or max(self.radius, 1e-3))
        full_lower, full_upper = self._full_bounds(lower, upper)
        self.guide_options = guide_options or GuideOptions()
        #: the interaction scale (problem units) human-pace quantities are relative to
        self.scale = self.guide_options.scale or problem_scale(self.radius, lower, upper)
        try:
            arms = lever_arms(robot.model, robot.collision_model)
        except HppIrrtError as exc:
            raise type(exc)(f"{name}: {exc}") from exc
        self.space = ConfigurationSpace(
            robot.model, full_lower, full_upper, self.rotation_weight, lever_arms=arms
        )
        if validation not in VALIDATIONS:
            raise ProblemError(
                f"{name}: unknown validation {validation!r}; known: {', '.join(VALIDATIONS)}"
            )
        #: whether the margin is the user's (else the validation's default)
        self.margin_given = security_margin is not None
        if security_margin is None:
            security_margin = (
                certified_margin(self.resolution, self.space.point_speed)
                if validation == "discretized"
                else 0.0
            )
        if not (np.isfinite(security_margin) and security_margin >= 0):
            raise ProblemError(f"{name}: security_margin must be >= 0, got {security_margin}")
        self.security_margin = float(security_margin)
        self.geometry_model = build_collision_model(robot, scene)
        self.checker = CollisionChecker(self.space, self.geometry_model, self.security_margin)
        self.path_validation: PathValidation = self._validation(validation, validation_options)
        self.steering: SteeringMethod = make_steering(self.space, _spec(steering, name))
        self.distance: Distance = make_distance(self.space, _spec(distance, name))
        start = self.check_query(start, "start")
        self.query = Query(start, None if goal is None else self.check_query(goal, "goal"))
        self.guide = None if guide is None else self._check_waypoints(guide, "guide")
        self.reference = (
            None if reference is None else self._check_waypoints(reference, "reference")
        )
        self.checker.stats.reset()

    @property
    def q_start(self) -> np.ndarray:
        """Start of the default query."""
        return self.query.start

    @property
    def q_goal(self) -> np.ndarray | None:
        """Goal of the default query (``None`` if goal-less)."""
        return self.query.goal

    def make_query(self, start, goal=None) -> Query:
        """A checked :class:`Query` on this problem (``goal=None``: goal-less)."""
        start = self.check_query(start, "start")
        return Query(start, None if goal is None else self.check_query(goal, "goal"))

    @property
    def root_joint(self) -> str:
        return self.robot.root_joint

    def _full_bounds(self, lower, upper) -> tuple[np.ndarray, np.ndarray]:
        dims = _TRANSLATION_DIMS[self.robot.root_joint]
        lower = np.asarray(lower, dtype=float).ravel()
        upper = np.asarray(upper, dtype=float).ravel()
        for what, values in (("lower", lower), ("upper", upper)):
            if values.shape != (dims,):
                raise ProblemError(
                    f"{self.name}: bounds.{what} must have {dims} values for a "
                    f"{self.robot.root_joint} root joint, got {values.size}: {values.tolist()}"
                )
        for i in range(dims):
            if not lower[i] < upper[i]:
                raise ProblemError(
                    f"{self.name}: inverted or empty bounds on axis {'xyz'[i]}: lower "
                    f"{lower[i]} >= upper {upper[i]}"
                )
        model = self.robot.model
        full_lower = model.lowerPositionLimit.copy()
        full_upper = model.upperPositionLimit.copy()
        full_lower[:dims], full_upper[:dims] = lower, upper
        return full_lower, full_upper

    def _validation(self, kind: str, options: dict[str, Any] | None) -> PathValidation:
        """The path validation ``kind`` with its ``options`` (continuous only)."""
        if kind != "continuous":
            if options:
                raise ProblemError(
                    f"{self.name}: validation_options {options} are for the continuous "
                    f"validation, not {kind!r}"
                )
            return VALIDATIONS[kind](self.checker, self.resolution)
        try:
            settings = ContinuousOptions(**(options or {}))
        except (TypeError, ValueError) as exc:
            raise ProblemError(f"{self.name}: validation_options {options}: {exc}") from exc
        return ContinuousPathValidation(self.checker, self.resolution, settings)

    def check_query(self, q, what: str) -> np.ndarray:
        """Validate a query configuration: raises naming the value, the colliding pair, or —
        for a configuration free of the obstacles but closer to them than the security
        margin — the clearance and which option, with which value, would accept it."""
        q = self.space.check(q, f"{self.name}: {what}")
        if not self.checker.in_collision(q):
            return q
        where = f"{self.name}: {what} configuration {q.tolist()}"
        pairs = self.checker.colliding_pairs(q, margin=0.0)
        if pairs:
            raise ConfigurationError(
                f"{where} is in collision: {pairs[0][0]} collides with {pairs[0][1]} (no margin "
                "or resolution makes it valid: move it out of the obstacle)"
            )
        clearance = self.checker.clearance(q)
        raise ConfigurationError(
            f"{where} is collision free but closer to the obstacles than the security margin: "
            f"{clearance.robot_geometry} is {_length(clearance.distance)} from "
            f"{clearance.obstacle_geometry}, the margin is {_length(self.security_margin)}; "
            f"{self._margin_hint(clearance.distance)}"
        )

    def _margin_hint(self, clearance: float) -> str:
        """What to change so that a configuration with ``clearance`` loads."""
        margin = _floor_significant(0.9 * clearance)
        continuous = 'validation = "continuous" (the default) certifies edges without a margin'
        if self.margin_given:
            hint = f"set security_margin below {_length(clearance)} (e.g. {margin:g})"
            return (
                hint
                if self.path_validation.kind == "continuous"
                else f"{hint}, or 0 with {continuous}"
            )
        resolution = _floor_significant(2.0 * clearance / self.space.point_speed)
        return (
            "the margin is the discretized validation's certified margin ½·resolution·κ "
            f"(κ = {self.space.point_speed:.3g}): use {continuous}, or set resolution <= "
            f"{resolution:g} (a smaller certified margin), or security_margin = 0 (edges not "
            "certified between samples)"
        )

    def _check_waypoints(self, waypoints, what: str) -> np.ndarray:
        waypoints = np.atleast_2d(np.asarray(waypoints, dtype=float))
        return np.array(
            [
                self.space.check(q, f"{self.name}: {what} waypoint {i}")
                for i, q in enumerate(waypoints)
            ]
        )

    def __repr__(self) -> str:
        return (
            f"Problem({self.name!r}, {self.robot.root_joint} robot {self.robot.urdf.name}, "
            f"{len(self.scene.collision_objects)} obstacles)"
        )


def _length(x: float) -> str:
    """A length in metres, readable: millimetres below 10 cm."""
    return f"{x * 1000:.3g} mm" if abs(x) < 0.1 else f"{x:.4g} m"


def _floor_significant(x: float, digits: int = 2) -> float:
    """``x`` rounded *down* to ``digits`` significant digits (a suggested value that works)."""
    if not x > 0:
        return 0.0
    scale = 10.0 ** (np.floor(np.log10(x)) - digits + 1)
    return float(np.floor(x / scale * (1 + 1e-12)) * scale)


# -- problem files --------------------------------------------------------------------------


def _spec(spec: str | dict[str, Any], name: str) -> dict[str, Any]:
    """``"bezier"`` → ``{"kind": "bezier"}``; dicts are copied."""
    if isinstance(spec, str):
        return {"kind": spec}
    if isinstance(spec, dict):
        return dict(spec)
    raise ProblemError(f"{name}: a steering method or distance is a name or a table, got {spec!r}")


def shipped_problems() -> list[str]:
    """Names of the problems shipped with hpp-irrt."""
    return sorted(p.stem for p in problems_dir().glob("*.toml"))


def find_problem_file(name_or_path: str | Path) -> Path:
    """The file of a shipped problem name, or the given path."""
    path = Path(name_or_path).expanduser()
    shipped = problems_dir() / f"{name_or_path}.toml"
    if path.is_dir() and shipped.is_file() and "/" not in str(name_or_path):
        return shipped  # a shipped name, run from a folder that has a sub-folder of that name
    if path.is_dir():
        inside = sorted(p.name for p in path.glob("*.toml"))
        listing = f"problem files in it: {', '.join(inside)}" if inside else "no .toml file in it"
        raise ProblemError(f"{path} is a directory, not a problem file ({listing})")
    if path.suffix == ".toml" or path.exists():
        if not path.is_file():
            raise ProblemError(f"{path}: no such problem file")
        return path.resolve()
    if shipped.is_file():
        return shipped
    raise ProblemError(
        f"unknown problem {str(name_or_path)!r}: not a file, and not a shipped problem "
        f"({', '.join(shipped_problems())})"
    )


def _require(table: dict, key: str, where: str, source: Path) -> Any:
    if key not in table:
        raise ProblemError(f"{source}: missing key {key!r} in [{where}]")
    return table[key]


def parse_configuration(entry: Any, root_joint: str, nq: int, where: str) -> np.ndarray:
    """A configuration from a problem-file entry: ``{q}``, ``{xyz, rpy}``, ``{xy, theta}``..."""
    if not isinstance(entry, dict):
        raise ProblemError(f"{where}: expected a table such as {{xyz = [...]}}, got {entry!r}")
    if "q" in entry:
        q = np.asarray(entry["q"], dtype=float).ravel()
        if q.shape != (nq,):
            raise ProblemError(f"{where}: q must have {nq} values for this robot, got {q.size}")
        return q
    try:
        if root_joint == "freeflyer":
            xyz = np.asarray(entry["xyz"], dtype=float)
            rpy = np.asarray(entry.get("rpy", [0.0, 0.0, 0.0]), dtype=float)
            if xyz.shape != (3,) or rpy.shape != (3,):
                raise ProblemError(
                    f"{where}: xyz and rpy need 3 values each, got {xyz.tolist()}, {rpy.tolist()}"
                )
            return pin.SE3ToXYZQUAT(pin.SE3(pin.rpy.rpyToMatrix(rpy), xyz))
        if root_joint == "planar":
            xy = np.asarray(entry["xy"], dtype=float)
            if xy.shape != (2,):
                raise ProblemError(f"{where}: xy needs 2 values, got {xy.tolist()}")
            theta = float(entry.get("theta", 0.0))
            return np.array([xy[0], xy[1], np.cos(theta), np.sin(theta)])
        xy = np.asarray(entry["xy"], dtype=float)
        if xy.shape != (2,):
            raise ProblemError(f"{where}: xy needs 2 values, got {xy.tolist()}")
        return xy
    except KeyError as exc:
        raise ProblemError(f"{where}: missing key {exc.args[0]!r} (or give q = [...])") from exc
    except (TypeError, ValueError) as exc:
        raise ProblemError(f"{where}: bad value: {exc}") from exc


def _generated_scene(generator: str, parameters: dict[str, Any], source: Path) -> Path:
    from . import scene_generators

    try:
        xml = scene_generators.generate(generator, **parameters)
    except KeyError as exc:
        raise ProblemError(f"{source}: [scene] generator: {exc.args[0]}") from exc
    except (TypeError, ValueError) as exc:
        raise ProblemError(f"{source}: [scene] generator {generator!r}: {exc}") from exc
    digest = hashlib.sha1(xml.encode()).hexdigest()[:12]
    path = cache_dir() / "scenes" / f"{generator}_{digest}.urdf"
    path.parent.mkdir(parents=True, exist_ok=True)
    if not path.exists():
        tmp = path.with_suffix(".tmp")
        tmp.write_text(xml)
        tmp.replace(path)
    return path


def load_problem(
    name_or_path: str | Path,
    parameters: dict[str, Any] | None = None,
    **options: Any,
) -> Problem:
    """Load a shipped problem by name (``"hole"``) or a problem file by path.

    Args:
        parameters: overrides of the scene generator's parameters (e.g. ``hole_size``).
        options: overrides of :class:`Problem` keyword arguments (``resolution``,
            ``extend_step``, ``rotation_weight``, ``security_margin``, ``validation``).
    """
    source = find_problem_file(name_or_path)
    try:
        data = tomllib.loads(source.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ProblemError(f"{source}: not valid TOML: {exc}") from exc
    base = source.parent
    dirs = package_dirs()

    def resolve(entry: str) -> Path:
        if entry.startswith("package://"):
            from .model import resolve_uri

            found = resolve_uri(entry, base, dirs)
            if found is None:
                raise ProblemError(f"{source}: cannot resolve {entry!r} in {dirs}")
            return found
        path = Path(entry).expanduser()
        return path if path.is_absolute() else (base / path).resolve()

    robot_table = _require(data, "robot", "robot", source)
    root_joint = _require(robot_table, "root_joint", "robot", source)
    if root_joint not in ROOT_JOINTS:
        raise ProblemError(
            f"{source}: [robot] root_joint {root_joint!r} unknown; known: {', '.join(ROOT_JOINTS)}"
        )
    robot = load_robot(resolve(_require(robot_table, "urdf", "robot", source)), root_joint)
    scene_table = data.get("scene", {})
    urdfs = [resolve(u) for u in scene_table.get("urdfs", [])]
    scene_parameters = {**scene_table.get("parameters", {}), **(parameters or {})}
    if "generator" in scene_table:
        urdfs.append(_generated_scene(scene_table["generator"], scene_parameters, source))
    elif parameters:
        raise ProblemError(
            f"{source}: has no [scene] generator, so it takes no parameters {parameters}"
        )
    scene = load_scene(urdfs)
    bounds = _require(data, "bounds", "bounds", source)
    nq = robot.nq

    def configuration(entry, where):
        return parse_configuration(entry, root_joint, nq, f"{source}: {where}")

    start = configuration(_require(data, "start", "start", source), "[start]")
    goal = configuration(data["goal"], "[goal]") if "goal" in data else None
    planner = data.get("planner", {})
    kwargs: dict[str, Any] = {
        "resolution": planner.get("resolution", 0.01),
        "extend_step": planner.get("extend_step", 0.2),
        "rotation_weight": robot_table.get("rotation_weight"),
        "security_margin": planner.get("security_margin"),
        "validation": planner.get("validation", "continuous"),
    }
    for part, default in (("steering", "straight"), ("distance", "weighted")):
        kind = planner.get(part, default)
        table = planner.get(kind, {}) if isinstance(kind, str) else {}
        if not isinstance(table, dict):
            raise ProblemError(f"{source}: [planner.{kind}] must be a table, got {table!r}")
        kwargs[part] = {"kind": kind, **table} if isinstance(kind, str) else kind
    kwargs.update(options)
    extras: dict[str, Any] = {}
    if "guide" in data:  # a guide, settings (scale, simulated user), or both
        if not isinstance(data["guide"], dict):
            raise ProblemError(f"{source}: [guide] must be a table, got {data['guide']!r}")
        extras["guide_options"] = GuideOptions.from_table(data["guide"], f"{source}: [guide]")
    for key in ("guide", "reference"):
        if key in data and (key == "reference" or "waypoints" in data[key] or len(data[key]) == 0):
            waypoints = _require(data[key], "waypoints", key, source)
            extras[key] = np.array(
                [configuration(w, f"[{key}] waypoint {i}") for i, w in enumerate(waypoints)]
            )
    try:
        problem = Problem(
            robot,
            scene,
            _require(bounds, "lower", "bounds", source),
            _require(bounds, "upper", "bounds", source),
            start,
            goal,
            name=data.get("name", source.stem),
            description=data.get("description", ""),
            source=source,
            parameters=scene_parameters,
            **kwargs,
            **extras,
        )
    except HppIrrtError as exc:
        if str(source) in str(exc):
            raise
        raise type(exc)(f"{source}: {exc}") from exc
    if "generator" in scene_table:
        from .scene_generators import passage_warning

        warning = passage_warning(
            scene_table["generator"],
            scene_parameters,
            robot.min_width(),
            problem.security_margin,
        )
        if warning:
            log.warning("%s: %s", problem.name, warning)
    return problem
