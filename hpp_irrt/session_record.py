"""Recording of an interactive session, and what replaying it needs.

A :class:`SessionRecord` (JSON) holds the problem (name, file, scene parameters and a
fingerprint), the planner's name, seed and options, every user state the planner consumed
with the step that consumed it, the number of steps, a digest of the final tree, and the
device log (samples with times, statistics). Replaying the events through the same
planner reproduces the same tree — :func:`hpp_irrt.session.replay` checks the digest —
which makes an interactive session a reproducible experiment.

Bad files fail clearly: truncated or corrupt JSON, missing keys, another format version,
or a record made on another problem (fingerprint mismatch).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path as FilePath
from typing import Any

import numpy as np

from .errors import HppIrrtError
from .forces import ForceOptions
from .interaction import InteractionEvent, UserState
from .planners import IRRTOptions
from .planners.tree import Tree
from .problem import Problem, load_problem
from .sampling import SamplingOptions

FORMAT_VERSION = 1


class SessionRecordError(HppIrrtError):
    """A session record cannot be read or does not match the problem."""


def tree_digest(tree: Tree) -> str:
    """SHA-256 of a tree's nodes and parents (equal digests: identical trees)."""
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(tree.nodes).tobytes())
    h.update(np.ascontiguousarray(tree.parents).tobytes())
    return h.hexdigest()


def problem_fingerprint(problem: Problem) -> dict[str, Any]:
    """What identifies a problem for replay: dimensions, query, resolution, scene."""
    return {
        "name": problem.name,
        "root_joint": problem.root_joint,
        "nq": problem.space.nq,
        "q_start": np.round(problem.q_start, 9).tolist(),
        "q_goal": None if problem.q_goal is None else np.round(problem.q_goal, 9).tolist(),
        "resolution": problem.resolution,
        "extend_step": problem.extend_step,
        "robot": problem.robot.urdf.name,
        "obstacles": len(problem.scene.collision_objects),
        "parameters": problem.parameters,
    }


def _options_from_dict(data: dict[str, Any]) -> IRRTOptions:
    data = dict(data)
    forces = ForceOptions(**data.pop("forces", {}))
    sampling = SamplingOptions(**data.pop("sampling", {}))
    return IRRTOptions(**data, forces=forces, sampling=sampling)


@dataclass
class SessionRecord:
    """A recorded interactive session (see the module docstring)."""

    problem: dict[str, Any]
    problem_file: str | None
    planner: str
    seed: int
    options: dict[str, Any]
    steps: int
    tree_digest: str
    solved: bool
    stats: dict[str, Any]
    event_list: list[dict[str, Any]]
    device: dict[str, Any]
    disconnected_at_step: int | None = None
    version: int = FORMAT_VERSION
    path: list[list[float]] = field(default_factory=list)

    @classmethod
    def from_run(
        cls, problem, planner, solution, options, device, device_log, disconnected_at_step
    ) -> SessionRecord:
        solution_path = solution.path
        return cls(
            problem=problem_fingerprint(problem),
            problem_file=None if problem.source is None else str(problem.source),
            planner=planner.name,
            seed=planner.seed,
            options=dataclasses.asdict(options),
            steps=solution.stats.steps,
            tree_digest=tree_digest(planner.trees[0]),
            solved=solution.solved,
            stats=solution.stats.as_dict(),
            event_list=[{"step": e.step, **e.state.to_dict()} for e in planner.events],
            device={
                "name": device.name,
                **device_log.summary(),
                "t": device_log.t,
                "q": device_log.q,
                "accepted": device_log.accepted,
            },
            disconnected_at_step=disconnected_at_step,
            path=[] if solution_path is None else solution_path.waypoints.tolist(),
        )

    def events(self) -> list[InteractionEvent]:
        return [InteractionEvent(int(e["step"]), UserState.from_dict(e)) for e in self.event_list]

    def planner_options(self) -> IRRTOptions:
        return _options_from_dict(self.options)

    # -- files -----------------------------------------------------------------------------
    def save(self, file: str | FilePath) -> FilePath:
        file = FilePath(file)
        file.parent.mkdir(parents=True, exist_ok=True)
        tmp = file.with_suffix(file.suffix + ".tmp")
        tmp.write_text(json.dumps(dataclasses.asdict(self)))
        tmp.replace(file)  # never a half-written record under the final name
        return file

    @classmethod
    def load(cls, file: str | FilePath) -> SessionRecord:
        file = FilePath(file)
        if not file.is_file():
            raise SessionRecordError(f"{file}: no such session record")
        try:
            data = json.loads(file.read_text())
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise SessionRecordError(
                f"{file}: truncated or corrupt session record ({exc})"
            ) from exc
        if not isinstance(data, dict):
            raise SessionRecordError(f"{file}: not a session record (a JSON object is expected)")
        if data.get("version") != FORMAT_VERSION:
            raise SessionRecordError(
                f"{file}: format version {data.get('version')!r}, "
                f"this hpp-irrt reads {FORMAT_VERSION}"
            )
        names = {f.name for f in dataclasses.fields(cls)}
        required = {
            f.name
            for f in dataclasses.fields(cls)
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        }
        missing = sorted(required - data.keys())
        if missing:
            raise SessionRecordError(
                f"{file}: truncated session record: missing {', '.join(missing)}"
            )
        record = cls(**{k: v for k, v in data.items() if k in names})
        steps = [e.get("step") for e in record.event_list]
        if any(s is None or s >= record.steps for s in steps):
            raise SessionRecordError(
                f"{file}: corrupt session record: events beyond its {record.steps} steps"
            )
        return record

    def load_problem(self) -> Problem:
        """The problem the session ran on (from its file, with its scene parameters)."""
        source = self.problem_file or self.problem["name"]
        return load_problem(
            source,
            self.problem.get("parameters") or None,
            resolution=self.problem["resolution"],
            extend_step=self.problem["extend_step"],
        )

    def check_problem(self, problem: Problem) -> None:
        """Raise if ``problem`` is not the one the session was recorded on."""
        now = problem_fingerprint(problem)
        diff = [k for k in self.problem if now.get(k) != self.problem[k]]
        if diff:
            detail = ", ".join(
                f"{k}: recorded {self.problem[k]!r}, given {now.get(k)!r}" for k in diff
            )
            raise SessionRecordError(
                f"session recorded on problem {self.problem['name']!r}, not this one ({detail})"
            )
