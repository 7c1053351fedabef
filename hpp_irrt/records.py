"""One self-describing record of a planning run or of an interactive session (JSON).

A :class:`Record` says what it is (``format``, ``version``, ``kind``: ``"run"`` or
``"session"``) and holds, flat at its top level so that anyone can re-check it without
hpp-irrt:

- the figures (:data:`FIGURES`): solved, planning time, iterations, nodes, collision checks,
  path lengths, shortcut time, wall time of the whole command;
- the path (``path``, after shortcut; ``path_before_shortcut``) with ``nq``, the
  ``root_joint`` and ``local_path``, which says how consecutive waypoints are joined: the
  geodesic of :class:`~hpp_irrt.configuration_space.ConfigurationSpace` — straight
  translation and constant-rate rotation about a fixed axis (R³ × SO(3), R² × SO(2), R²) —
  not ``pinocchio.interpolate``'s screw motion (SE(3), SE(2)), which is another curve;
- the absolute paths of the robot and scene URDFs; a scene generated into the user's cache
  (which may vanish) is written next to the record and named from there;
- ``problem``: the fingerprint of the problem (:func:`problem_fingerprint`): everything that
  decides the planner's tree, content hashes of every URDF and mesh included.

A session record adds what an exact replay needs: the planner's options, every user state
the planner consumed with its step (``event_list``, with their count and digest, so that a
cut file is recognised), the number of steps, a digest of the final tree and the device log.
:func:`hpp_irrt.session.replay` re-runs the events and checks the digest; :meth:`check_problem`
refuses a problem that differs from the recorded one, naming the field.

Benchmark campaigns keep one :class:`RunResult` row per run, whose figure columns are the
record's :data:`FIGURES`.

Bad files fail clearly (:class:`RecordError`): missing, truncated or corrupt JSON, another
format or version, missing keys, cut events, a run record where a session record is needed.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import os
import shutil
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path as FilePath
from typing import Any

import numpy as np

from .errors import HppIrrtError
from .forces import ForceOptions
from .interaction import InteractionEvent, UserState
from .planners import IRRTOptions
from .planners.tree import Tree
from .problem import Problem, load_problem
from .resources import cache_dir
from .sampling import SamplingOptions
from .steering.path import Path

log = logging.getLogger(__name__)

FORMAT = "hpp-irrt record"
FORMAT_VERSION = 2
KINDS = ("run", "session")

#: The figures of a run: record fields, and the figure columns of a benchmark row.
FIGURES = (
    "solved",
    "time",
    "iterations",
    "nodes",
    "collision_checks",
    "collision_seconds",
    "path_length_before_shortcut",
    "path_length",
    "shortcut_time",
)


class RecordError(HppIrrtError):
    """A record cannot be read, is not the kind needed, or does not match the problem."""


# -- what identifies a problem ---------------------------------------------------------------


def file_digest(path: str | os.PathLike) -> str:
    """SHA-256 of a file's content."""
    return hashlib.sha256(FilePath(path).read_bytes()).hexdigest()


def _floats(values: Any) -> list[float | None]:
    """A vector as JSON numbers (rounded to 1e-12; infinite bounds as ``None``)."""
    return [round(float(v), 12) if np.isfinite(v) else None for v in np.ravel(values)]


def local_path_description(problem: Problem) -> dict[str, Any]:
    """How the waypoints of a recorded path are joined (see the module docstring): the
    problem's steering method — a geodesic (below), or Bézier curves whose inner control
    points are recorded beside the waypoints (``path_params``)."""
    steering = problem.steering.describe()
    if steering["kind"] != "straight":
        return {
            **steering,
            "formula": "cubic Bezier c(u) with control points (x0 y0), (p0 p1), (p2 p3), "
            "(x1 y1) from path_params row i = (p0 p1 p2 p3 d); heading = atan2(d * dc/du); "
            "d = 0: a turn in place at (x0 y0) from angle p0 by p1 radians",
        }
    return _geodesic_description(problem.root_joint)


def _geodesic_description(root_joint: str) -> dict[str, str]:
    translation = "straight line at constant speed"
    curves = {
        "freeflyer": (
            "R3 x SO(3)",
            "shortest-arc slerp of the quaternion (x y z qx qy qz qw), at constant rate",
            "SE(3) screw motion",
        ),
        "planar": (
            "R2 x SO(2)",
            "shortest turn of the angle atan2(sin, cos) (x y cos sin), at constant rate",
            "SE(2) screw motion",
        ),
        "translation2d": ("R2", "none (x y)", "the same straight line"),
    }
    space, rotation, screw = curves.get(root_joint, ("unknown", "unknown", "unknown"))
    return {
        "kind": "geodesic",
        "space": space,
        "translation": translation,
        "rotation": rotation,
        "parameter": "both together, from waypoint i at 0 to waypoint i+1 at 1",
        "not": f"pinocchio.interpolate, which follows the {screw}",
    }


def problem_fingerprint(problem: Problem) -> dict[str, Any]:
    """Everything about ``problem`` that decides a planner's tree, as JSON data.

    The one place to extend when the core gains choices that change the tree (steering
    methods, distances, validation kinds): a replay refuses a problem whose fingerprint
    differs from the recorded one, naming the first differing field.
    """
    space = problem.space
    files = [["robot", p.name, file_digest(p)] for p in problem.robot.files]
    files += [["scene", p.name, file_digest(p)] for p in problem.scene.files]
    return {
        "name": problem.name,
        "root_joint": problem.root_joint,
        "nq": space.nq,
        "lower": _floats(space.lower),
        "upper": _floats(space.upper),
        "q_start": _floats(problem.q_start),
        "q_goal": None if problem.q_goal is None else _floats(problem.q_goal),
        "resolution": problem.resolution,
        "extend_step": problem.extend_step,
        "rotation_weight": space.rotation_weight,
        "security_margin": problem.security_margin,
        "validation": problem.path_validation.kind,
        "verdicts": problem.path_validation.describe().get("verdicts"),
        "steering": problem.steering.describe(),
        "distance": problem.distance.describe(),
        "local_path": local_path_description(problem)["kind"],
        "parameters": dict(problem.parameters),
        "robot": problem.robot.urdf.name,
        "obstacles": len(problem.scene.collision_objects),
        "files": files,
    }


def with_legacy_fields(fingerprint: Mapping[str, Any]) -> dict[str, Any]:
    """A recorded fingerprint with the fields it predates filled in as its tree was grown:
    ``verdicts`` ``"gallop"`` for a continuous validation (records older than the
    dichotomy verdicts), ``None`` for a discretized one."""
    out = dict(fingerprint)
    if "verdicts" not in out:
        out["verdicts"] = "gallop" if out.get("validation") == "continuous" else None
    return out


def validation_options(fingerprint: Mapping[str, Any]) -> dict[str, Any] | None:
    """The ``validation_options`` of :class:`~hpp_irrt.problem.Problem` that rebuild a
    recorded fingerprint's validation."""
    verdicts = with_legacy_fields(fingerprint)["verdicts"]
    return None if verdicts is None else {"verdicts": verdicts}


def fingerprint_differences(recorded: Mapping[str, Any], given: Mapping[str, Any]) -> list[str]:
    """What differs between two fingerprints, one phrase per field (empty: the same); the
    recorded one read with :func:`with_legacy_fields`."""
    recorded = with_legacy_fields(recorded)
    out = []
    for key in recorded.keys() | given.keys():
        a, b = recorded.get(key), given.get(key)
        if a == b:
            continue
        if key == "files" and isinstance(a, list) and isinstance(b, list):
            out += _file_differences(a, b)
        else:
            out.append(f"{key}: recorded {a!r}, given {b!r}")
    return sorted(out)


def _file_differences(recorded: list, given: list) -> list[str]:
    out = []
    mine = {(role, name): digest for role, name, digest in recorded}
    theirs = {(role, name): digest for role, name, digest in given}
    for role, name in mine.keys() - theirs.keys():
        out.append(f"{role} file {name}: recorded, not in the given problem")
    for role, name in theirs.keys() - mine.keys():
        out.append(f"{role} file {name}: in the given problem, not recorded")
    for key in mine.keys() & theirs.keys():
        if mine[key] != theirs[key]:
            out.append(f"{key[0]} file {key[1]}: its content differs from the recorded one")
    return out or ["files: recorded in another order"]


def tree_digest(trees: Tree | list[Tree]) -> str:
    """SHA-256 of the nodes and parents of a tree, or of a planner's trees in order (equal
    digests: identical trees; one tree gives the digest it always had)."""
    h = hashlib.sha256()
    for tree in [trees] if isinstance(trees, Tree) else trees:
        h.update(np.ascontiguousarray(tree.nodes).tobytes())
        h.update(np.ascontiguousarray(tree.parents).tobytes())
    return h.hexdigest()


def events_digest(event_list: list[dict[str, Any]]) -> str:
    """SHA-256 of recorded events (a cut or edited event list no longer matches)."""
    return hashlib.sha256(json.dumps(event_list, sort_keys=True).encode()).hexdigest()


def _options_from_dict(data: dict[str, Any], planner: str = "irrt") -> IRRTOptions:
    from .planners import INTERACTIVE_PLANNERS

    data = dict(data)
    # records written before these options existed grew their trees with every prefix,
    # exact nearest neighbours, and (approximate ones) an exact scan of the newest nodes
    data.setdefault("partial", "always")
    data.setdefault("nearest_approximation", 0.0)
    data.setdefault("nearest_scan", "exact")
    forces = ForceOptions(**data.pop("forces", {}))
    sampling = SamplingOptions(**data.pop("sampling", {}))
    options = INTERACTIVE_PLANNERS.get(planner, INTERACTIVE_PLANNERS["irrt"]).Options
    return options(**data, forces=forces, sampling=sampling)


def _waypoints(path: Any) -> list[list[float]]:
    return [] if path is None else np.asarray(path.waypoints).tolist()


def _path_params(path: Any) -> list[list[float]]:
    """The inner parameters of a path's local paths (none for straight paths)."""
    local = getattr(path, "local_paths", None)
    if local is None or not local.params.shape[1]:
        return []
    return np.asarray(local.params).tolist()


# -- the record --------------------------------------------------------------------------------


@dataclass
class Record:
    """A run or a session (see the module docstring); ``kind`` says which."""

    kind: str
    problem: dict[str, Any]
    planner: str
    seed: int
    solved: bool
    time: float
    iterations: int
    nodes: int
    collision_checks: int
    collision_seconds: float
    termination: str
    steps: int = 0
    path_length: float | None = None
    path_length_before_shortcut: float | None = None
    shortcut_time: float = 0.0
    wall_time: float | None = None  # the whole command (loading, planning, shortcut), s
    nq: int = 0
    root_joint: str = ""
    local_path: dict[str, str] = field(default_factory=dict)
    robot_urdf: str = ""
    scene_urdfs: list[str] = field(default_factory=list)
    resolution: float = 0.0
    security_margin: float = 0.0
    parameters: dict[str, Any] = field(default_factory=dict)
    problem_file: str | None = None
    options: dict[str, Any] = field(default_factory=dict)
    path: list[list[float]] = field(default_factory=list)
    #: inner parameters of each local path of ``path`` (see ``local_path``; [] if straight)
    path_params: list[list[float]] = field(default_factory=list)
    path_before_shortcut: list[list[float]] = field(default_factory=list)
    extra: dict[str, Any] = field(default_factory=dict)
    # a session's replay data (``None`` in a run record)
    tree_digest: str | None = None
    event_list: list[dict[str, Any]] | None = None
    event_count: int | None = None
    events_digest: str | None = None
    device: dict[str, Any] | None = None
    disconnected_at_step: int | None = None
    format: str = FORMAT
    version: int = FORMAT_VERSION

    def load_problem(self) -> Problem:
        """The problem the run ran on: its file (or shipped name) with its parameters and
        every recorded override (resolution, extend step, rotation weight, security margin,
        steering method, distance)."""
        fingerprint = self.problem or {}
        missing = [k for k in ("name", "resolution", "extend_step") if k not in fingerprint]
        if missing:
            raise RecordError(f"the record does not describe its problem (no {', '.join(missing)})")
        source = self.problem_file or fingerprint["name"]
        if self.problem_file and not FilePath(self.problem_file).is_file():
            raise RecordError(
                f"the session's problem file {self.problem_file} no longer exists: pass the "
                "problem to replay()"
            )
        return load_problem(
            source,
            fingerprint.get("parameters") or None,
            resolution=fingerprint["resolution"],
            extend_step=fingerprint["extend_step"],
            rotation_weight=fingerprint.get("rotation_weight"),
            security_margin=fingerprint.get("security_margin"),
            validation=fingerprint.get("validation", "discretized"),
            validation_options=validation_options(fingerprint),
            **{part: fingerprint[part] for part in ("steering", "distance") if part in fingerprint},
        )

    def check_problem(self, problem: Problem) -> None:
        """Raise :class:`RecordError` naming each field where ``problem`` differs from the
        problem the record was made on."""
        differences = fingerprint_differences(self.problem, problem_fingerprint(problem))
        if differences:
            hint = (
                ""
                if self.problem_file
                else " — the session ran on a problem built in code: pass it to replay()"
            )
            raise RecordError(
                f"session recorded on problem {self.problem['name']!r}, not this one "
                f"({'; '.join(differences)}){hint}"
            )

    def path_object(self, problem: Problem) -> Path | None:
        """The recorded path as a :class:`~hpp_irrt.steering.Path` of ``problem``'s local
        paths (straight geodesics, or Bézier curves from ``path_params``)."""
        if not self.path:
            return None
        waypoints = np.asarray(self.path, dtype=float)
        if not self.path_params:
            return Path(problem.space, waypoints)
        local = problem.steering.paths(waypoints[:-1], waypoints[1:], np.asarray(self.path_params))
        return Path(problem.space, local_paths=local)

    # -- building ------------------------------------------------------------------------------
    @classmethod
    def of_problem(cls, problem: Problem, **values: Any) -> Record:
        """A record of a run on ``problem``: its fingerprint and re-check data, plus ``values``."""
        return cls(
            problem=problem_fingerprint(problem),
            nq=problem.space.nq,
            root_joint=problem.root_joint,
            local_path=local_path_description(problem),
            robot_urdf=str(problem.robot.urdf),
            scene_urdfs=[str(u) for u in problem.scene.urdfs],
            resolution=problem.resolution,
            security_margin=problem.security_margin,
            parameters=dict(problem.parameters),
            problem_file=None if problem.source is None else str(problem.source),
            **values,
        )

    def with_shortcut(self, path: Any, shortcut_time: float) -> Record:
        """This record with the shortcut-optimised ``path`` (a :class:`~hpp_irrt.path.Path`)."""
        if path is None:
            return dataclasses.replace(self, shortcut_time=shortcut_time)
        return dataclasses.replace(
            self,
            path=_waypoints(path),
            path_params=_path_params(path),
            path_length=path.length,
            shortcut_time=shortcut_time,
        )

    def as_run(self) -> Record:
        """The run part of this record (figures and path), without a session's replay data."""
        if self.kind == "run":
            return self
        return Record(
            **{
                **self.to_dict(),
                "kind": "run",
                "tree_digest": None,
                "event_list": None,
                "event_count": None,
                "events_digest": None,
                "device": None,
            }
        )

    @property
    def stats(self) -> dict[str, Any]:
        """The planner's statistics (the fields of :class:`~hpp_irrt.planners.PlannerStats`)."""
        names = ("iterations", "steps", "nodes", "collision_checks", "collision_seconds")
        return {
            **{n: getattr(self, n) for n in names},
            "time": self.time,
            "solved": self.solved,
            "termination": self.termination,
        }

    def summary(self) -> str:
        """Two lines for a terminal: the run and its figures."""
        length = "-" if self.path_length is None else f"{self.path_length:.3f}"
        wall = "" if self.wall_time is None else f"  wall time {self.wall_time:.2f} s"
        return (
            f"problem {self.problem.get('name')}  planner {self.planner}  seed {self.seed}\n"
            f"solved {self.solved}  planning time {self.time:.3f} s  "
            f"shortcut time {self.shortcut_time:.3f} s{wall}  iterations {self.iterations}  "
            f"nodes {self.nodes}  collision checks {self.collision_checks}  path length {length}"
        )

    # -- files ---------------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=None if self.kind == "session" else 1)

    def write(self, file: str | os.PathLike) -> FilePath:
        """Write the record to ``file`` (atomically; a scene URDF generated into the cache is
        copied next to it, as ``<file stem>.<scene>.urdf``, and named from there)."""
        file = FilePath(file).expanduser().absolute()
        record = dataclasses.replace(self, scene_urdfs=_outside_cache(self.scene_urdfs, file))
        tmp = file.with_name(f".{file.name}.tmp")
        try:
            tmp.write_text(record.to_json())
            tmp.replace(file)  # never a half-written record under the final name
        finally:
            tmp.unlink(missing_ok=True)
        return file

    save = write

    @classmethod
    def read(cls, file: str | os.PathLike) -> Record:
        """Read a record of any kind (a :class:`SessionRecord` if it is one)."""
        file = FilePath(file)
        data = _read_json(file, "session record" if cls is SessionRecord else "record")
        kind = data.get("kind")
        target = SessionRecord if kind == "session" else Record
        record = target(**{k: v for k, v in data.items() if k in _NAMES})
        record._check_consistency(file)
        if isinstance(record, cls):
            return record
        raise RecordError(
            f"{file} is a {kind} record of `hpp-irrt plan` or `interactive --json`: it holds the "
            "figures and the path, not the device events a replay needs; record a session with "
            "`hpp-irrt interactive --record FILE`"
        )

    load = read

    def _check_consistency(self, file: FilePath) -> None:
        if self.kind not in KINDS:
            raise RecordError(f"{file}: unknown record kind {self.kind!r} (known: run, session)")
        if not isinstance(self.problem, dict) or "name" not in self.problem:
            raise RecordError(f"{file}: corrupt record: 'problem' holds no problem fingerprint")


def _outside_cache(urdfs: list[str], record: FilePath) -> list[str]:
    """``urdfs`` with those in the user's cache copied next to ``record`` (caches vanish)."""
    cache = cache_dir().resolve()
    out = []
    for entry in urdfs:
        source = FilePath(entry)
        if source.resolve().is_relative_to(cache) and source.is_file():
            copy = record.with_name(f"{record.stem}.{source.name}")
            shutil.copyfile(source, copy)
            out.append(str(copy))
        else:
            out.append(entry)
    return out


_NAMES = {f.name for f in fields(Record)}
_REQUIRED = {
    f.name
    for f in fields(Record)
    if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
}
_SESSION_FIELDS = ("tree_digest", "event_list", "event_count", "events_digest", "device")


def _read_json(file: FilePath, what: str) -> dict[str, Any]:
    if file.is_dir():
        raise RecordError(f"{file} is a directory, not a {what}")
    if not file.is_file():
        raise RecordError(f"{file}: no such {what}")
    try:
        data = json.loads(file.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise RecordError(f"{file}: truncated or corrupt record ({exc})") from None
    if not isinstance(data, dict):
        raise RecordError(f"{file}: not an hpp-irrt record (a JSON object is expected)")
    if data.get("format") != FORMAT:
        if data.get("version") == 1:
            raise RecordError(
                f"{file}: a session record of format version 1 (an older hpp-irrt, whose "
                f"records do not fingerprint the problem); this hpp-irrt reads version "
                f"{FORMAT_VERSION}: record the session again"
            )
        raise RecordError(
            f'{file}: not an hpp-irrt record (no "format": "{FORMAT}" key; a run record '
            "of an hpp-irrt older than format version 2?)"
        )
    if data.get("version") != FORMAT_VERSION:
        raise RecordError(
            f"{file}: record format version {data.get('version')!r}, this hpp-irrt reads "
            f"{FORMAT_VERSION}"
        )
    missing = sorted(_REQUIRED - data.keys())
    if missing:
        raise RecordError(f"{file}: truncated record: missing {', '.join(missing)}")
    return data


class SessionRecord(Record):
    """A record of ``kind == "session"``: what an exact replay needs (module docstring)."""

    @classmethod
    def from_run(
        cls, problem, planner, solution, options, device, device_log, disconnected_at_step
    ) -> SessionRecord:
        """The :class:`SessionRecord` of a finished session (path before any shortcut)."""
        event_list = [{"step": e.step, **e.state.to_dict()} for e in planner.events]
        return cls.of_problem(
            problem,
            kind="session",
            **_run_values(planner, solution, solution.path, 0.0),
            options=dataclasses.asdict(options),
            tree_digest=tree_digest(planner.trees),
            event_list=event_list,
            event_count=len(event_list),
            events_digest=events_digest(event_list),
            device={
                "name": device.name,
                **device_log.summary(),
                "t": device_log.t,
                "q": device_log.q,
                "accepted": device_log.accepted,
            },
            disconnected_at_step=disconnected_at_step,
        )

    def _check_consistency(self, file: FilePath) -> None:
        super()._check_consistency(file)
        missing = [name for name in _SESSION_FIELDS if getattr(self, name) is None]
        if missing:
            raise RecordError(f"{file}: truncated session record: missing {', '.join(missing)}")
        events = self.event_list
        if len(events) != self.event_count:
            raise RecordError(
                f"{file}: cut session record: it holds {len(events)} of the {self.event_count} "
                "events recorded, so its replay cannot give the recorded tree"
            )
        if events_digest(events) != self.events_digest:
            raise RecordError(
                f"{file}: corrupt session record: its events were edited (their digest "
                "does not match the recorded one)"
            )
        steps = [e.get("step") if isinstance(e, dict) else None for e in events]
        if any(not isinstance(s, int) or not 0 <= s < self.steps for s in steps):
            raise RecordError(
                f"{file}: corrupt session record: events outside its {self.steps} steps"
            )
        samples = self.device.get("samples")
        if samples is not None and len(self.device.get("t", [])) != samples:
            raise RecordError(
                f"{file}: cut session record: its device log holds "
                f"{len(self.device.get('t', []))} of {samples} samples"
            )

    def events(self) -> list[InteractionEvent]:
        return [InteractionEvent(int(e["step"]), UserState.from_dict(e)) for e in self.event_list]

    def planner_options(self) -> IRRTOptions:
        return _options_from_dict(self.options, self.planner)


#: Names kept for the record formats they replace.
RunRecord = Record
SessionRecordError = RecordError


def run_record(
    problem: Problem,
    planner: Any,
    solution: Any,
    path: Any = None,
    shortcut_time: float = 0.0,
    extra: dict[str, Any] | None = None,
) -> Record:
    """The run :class:`Record` of a finished solve (``path``: after shortcut, if any)."""
    return Record.of_problem(
        problem,
        kind="run",
        **_run_values(planner, solution, path, shortcut_time),
        options=_options_dict(getattr(planner, "options", None)),
        extra=dict(extra or {}),
    )


def _run_values(planner: Any, solution: Any, path: Any, shortcut_time: float) -> dict[str, Any]:
    """The record fields of a finished solve: figures and paths."""
    stats = solution.stats
    return {
        "planner": planner.name,
        "seed": planner.seed,
        "solved": solution.solved,
        "time": stats.time,
        "iterations": stats.iterations,
        "nodes": stats.nodes,
        "collision_checks": stats.collision_checks,
        "collision_seconds": stats.collision_seconds,
        "termination": stats.termination,
        "steps": stats.steps,
        "path_length": None if path is None else path.length,
        "path_length_before_shortcut": None if solution.path is None else solution.path.length,
        "shortcut_time": shortcut_time,
        "path": _waypoints(path),
        "path_params": _path_params(path),
        "path_before_shortcut": _waypoints(solution.path),
    }


def _options_dict(options: Any) -> dict[str, Any]:
    return dataclasses.asdict(options) if dataclasses.is_dataclass(options) else {}


# -- benchmark rows ----------------------------------------------------------------------------


@dataclass
class RunResult:
    """One row of a benchmark campaign's table; its figure columns are :data:`FIGURES`.

    Paths are kept out of the table (:meth:`to_row`).
    """

    key: str
    problem: str
    config: str  # problem configuration id, e.g. ``hole:hole_size=0.3``
    parameters: str  # JSON of the scene-generator parameters
    planner: str  # ``irrt``, ``rrt``, ``ompl:RRT``, ``hpp:BiRRTPlanner``...
    library: str  # ``ours``, ``ompl``, ``hpp``
    user: str  # simulated-user level of ``irrt`` runs, else ""
    label: str  # planner and user, e.g. ``irrt:novice``
    seed: int
    time_limit: float
    iteration_limit: int | None
    status: str
    solved: bool
    time: float | None  # planner's own time (s) to the solution or to giving up
    iterations: int | None
    nodes: int | None
    collision_checks: int | None
    collision_seconds: float | None
    checks_per_second: float | None
    path_length_before_shortcut: float | None  # hpp-irrt's metric
    path_length: float | None  # after the planner library's own shortcut/simplifier
    shortcut_time: float | None
    failure: str  # reason when not solved ("" when solved)
    recheck: str  # verdict of :mod:`hpp_irrt.bench.recheck` on the final path
    recheck_samples: int
    recheck_depth: float  # deepest penetration (m) found by the re-check
    wall_time: float  # whole worker process, outside view (s)
    host: str
    extra: str = "{}"  # JSON: device statistics of IRRT runs, peer specifics
    commit: str = ""  # hpp-irrt commit of the campaign session that ran it ("" : not recorded)
    # what the planner effectively checked (:mod:`hpp_irrt.bench.fairness`; "" / None: not
    # recorded): its edge validation, resolution, security margin (m) and whether certified
    validation: str = ""
    resolution: float | None = None
    security_margin: float | None = None
    certified: bool | None = None
    path: list[list[float]] = field(default_factory=list, repr=False)
    path_before_shortcut: list[list[float]] = field(default_factory=list, repr=False)

    @classmethod
    def from_figures(cls, figures: Mapping[str, Any], **columns: Any) -> RunResult:
        """A row whose :data:`FIGURES` come from ``figures`` (a record's dict, or a peer's
        result of the same keys) and whose other columns are ``columns``."""
        return cls(**{name: figures.get(name) for name in FIGURES}, **columns)

    def to_row(self) -> dict[str, Any]:
        row = dataclasses.asdict(self)
        row.pop("path")
        row.pop("path_before_shortcut")
        return row

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RunResult:
        names = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in data.items() if k in names})


__all__ = [
    "FIGURES",
    "FORMAT",
    "FORMAT_VERSION",
    "Record",
    "RecordError",
    "RunRecord",
    "RunResult",
    "SessionRecord",
    "SessionRecordError",
    "events_digest",
    "file_digest",
    "fingerprint_differences",
    "local_path_description",
    "problem_fingerprint",
    "run_record",
    "tree_digest",
    "validation_options",
    "with_legacy_fields",
]
