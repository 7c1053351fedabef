"""A planning run — planner, then path optimizer — and its record, as written to JSON.

The record holds the figures (solved, time, iterations, nodes, collision checks, path
lengths) and everything needed to re-check the path independently of hpp-irrt: the
configurations, ``nq``, the root joint and the absolute paths of the robot and scene URDFs.
"""

from __future__ import annotations

import json
import logging
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path as FilePath
from typing import Any

import numpy as np

from .optimizers import RandomShortcut, RandomShortcutOptions
from .planners import PLANNERS, Planner, Solution
from .problem import Problem
from .steering.path import Path

log = logging.getLogger(__name__)


@dataclass
class RunRecord:
    """Figures and path of one run (see the module docstring)."""

    problem: str
    planner: str
    seed: int
    solved: bool
    time: float
    iterations: int
    nodes: int
    collision_checks: int
    collision_seconds: float
    path_length: float | None
    path_length_before_shortcut: float | None
    shortcut_time: float
    termination: str
    nq: int
    root_joint: str
    robot_urdf: str
    scene_urdfs: list[str]
    resolution: float
    security_margin: float
    parameters: dict[str, Any] = field(default_factory=dict)
    path: list[list[float]] = field(default_factory=list)
    extra: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> str:
        return json.dumps(asdict(self), indent=1)

    def write(self, file: str | FilePath) -> None:
        file = FilePath(file)
        file.parent.mkdir(parents=True, exist_ok=True)
        file.write_text(self.to_json())

    @classmethod
    def read(cls, file: str | FilePath) -> RunRecord:
        return cls(**json.loads(FilePath(file).read_text()))

    def summary(self) -> str:
        length = "-" if self.path_length is None else f"{self.path_length:.3f}"
        return (
            f"problem {self.problem}  planner {self.planner}  seed {self.seed}\n"
            f"solved {self.solved}  time {self.time:.3f} s  iterations {self.iterations}  "
            f"nodes {self.nodes}  collision checks {self.collision_checks}  path length {length}"
        )


def make_planner(name: str, problem: Problem, seed: int = 0, options: Any = None) -> Planner:
    """A planner by name (``rrt``, ``rrtconnect``, ``irrt``...)."""
    try:
        cls = PLANNERS[name]
    except KeyError:
        raise ValueError(
            f"unknown planner {name!r}; known planners: {', '.join(sorted(PLANNERS))}"
        ) from None
    return cls(problem, options, seed)


def record(
    problem: Problem,
    planner: Planner,
    solution: Solution,
    path: Path | None,
    shortcut_time: float = 0.0,
    extra: dict[str, Any] | None = None,
) -> RunRecord:
    """The :class:`RunRecord` of a finished run."""
    stats = solution.stats
    return RunRecord(
        problem=problem.name,
        planner=planner.name,
        seed=planner.seed,
        solved=solution.solved,
        time=stats.time,
        iterations=stats.iterations,
        nodes=stats.nodes,
        collision_checks=stats.collision_checks,
        collision_seconds=stats.collision_seconds,
        path_length=None if path is None else path.length,
        path_length_before_shortcut=None if solution.path is None else solution.path.length,
        shortcut_time=shortcut_time,
        termination=stats.termination,
        nq=problem.space.nq,
        root_joint=problem.root_joint,
        robot_urdf=str(problem.robot.urdf),
        scene_urdfs=[str(u) for u in problem.scene.urdfs],
        resolution=problem.resolution,
        security_margin=problem.security_margin,
        parameters=problem.parameters,
        path=[] if path is None else np.asarray(path.waypoints).tolist(),
        extra=dict(extra or {}),
    )


def plan(
    problem: Problem,
    planner: str | Planner = "rrtconnect",
    seed: int = 0,
    time_limit: float = 10.0,
    shortcut: RandomShortcutOptions | None = None,
) -> tuple[RunRecord, Solution, Path | None]:
    """Solve ``problem`` then shorten the path; returns (record, solution, optimised path)."""
    if not isinstance(planner, Planner):
        planner = make_planner(planner, problem, seed)
    solution = planner.solve(time_limit=time_limit)
    path, spent = solution.path, 0.0
    if path is not None:
        start = time.perf_counter()
        path = RandomShortcut(problem, shortcut, seed).optimize(path)
        spent = time.perf_counter() - start
    return record(problem, planner, solution, path, spent), solution, path
