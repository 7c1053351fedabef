"""What a campaign runs: problem configurations, planners, users, seeds — and one run.

Text forms (the command line's):

problem
    ``NAME`` or ``NAME:KEY=VALUE[:KEY=VALUE...]`` — a shipped problem or a problem file,
    with scene-generator parameters, e.g. ``hole:hole_size=0.30``. A *sweep*
    (``--sweep hole_size=0.34,0.30``) expands every problem whose scene generator takes
    that parameter into one configuration per value.
planner
    ``irrt``, ``birrt``, ``rrt``, ``rrtconnect`` (ours), ``ompl:NAME`` (any OMPL geometric planner,
    e.g. ``ompl:RRTConnect``), ``hpp:NAME`` (an HPP path planner, e.g.
    ``hpp:BiRRTPlanner``). ``irrt`` and ``birrt`` run once per simulated-user level
    (``--users``).
seeds
    ``A:B`` (``A`` … ``B − 1``), or a comma list ``0,3,7``.
time limits
    ``S`` for every problem, or ``S,NAME=S2,...`` (``NAME`` a problem name or a
    configuration id such as ``hole:hole_size=0.26``).
"""

from __future__ import annotations

import hashlib
import json
import re
from dataclasses import asdict, dataclass, field
from typing import Any

from ..errors import HppIrrtError
from ..scene_generators import parameter_value

#: Planners of hpp-irrt that a campaign can run (``irrt``, ``birrt`` need a user level).
OUR_PLANNERS = ("irrt", "birrt", "rrt", "rrtconnect")
#: Our planners guided by a simulated user.
GUIDED = ("irrt", "birrt")
#: Levels of the simulated user (:data:`hpp_irrt.devices.DEXTERITIES`).
USERS = ("novice", "medium", "expert")
#: Peer libraries, by prefix, and how to install each.
PEERS = {
    "ompl": "pip install 'hpp-irrt[bench]' (the `ompl` wheel)",
    "hpp": (
        "a separate venv with `pip install 'hpp-irrt[hpp]'` (hpp-python, hpp-core), "
        "passed as --hpp-python PATH or HPP_IRRT_HPP_PYTHON"
    ),
}


class BenchError(HppIrrtError):
    """A campaign is misconfigured (unknown name, bad range, output of another campaign)."""


def _format_value(value: Any) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


@dataclass(frozen=True)
class ProblemConfig:
    """A problem and its scene-generator parameters (``hole`` with ``hole_size=0.30``)."""

    name: str
    parameters: tuple[tuple[str, Any], ...] = ()

    @classmethod
    def parse(cls, text: str) -> ProblemConfig:
        name, *items = text.strip().split(":")
        if not name:
            raise BenchError(f"empty problem name in {text!r}")
        parameters = []
        for item in items:
            key, sep, value = item.partition("=")
            if not sep or not key:
                raise BenchError(f"problem {text!r}: expected NAME:KEY=VALUE, got {item!r}")
            parameters.append((key, parameter_value(value)))
        return cls(name, tuple(sorted(parameters)))

    def with_parameter(self, key: str, value: Any) -> ProblemConfig:
        parameters = dict(self.parameters)
        parameters[key] = value
        return ProblemConfig(self.name, tuple(sorted(parameters.items())))

    @property
    def id(self) -> str:
        """``hole:hole_size=0.3`` — unique, parseable back with :meth:`parse`."""
        return ":".join([self.name, *(f"{k}={_format_value(v)}" for k, v in self.parameters)])

    @property
    def label(self) -> str:
        """``hole 0.3`` — for tables and plots."""
        values = " ".join(_format_value(v) for _, v in self.parameters)
        return f"{self.name} {values}".strip()

    @property
    def parameter_dict(self) -> dict[str, Any]:
        return dict(self.parameters)


@dataclass(frozen=True)
class PlannerId:
    """A planner of a campaign: ``library`` (``ours``, ``ompl``, ``hpp``) and ``name``."""

    library: str
    name: str

    @classmethod
    def parse(cls, text: str) -> PlannerId:
        text = text.strip()
        prefix, sep, name = text.partition(":")
        if sep:
            if prefix not in PEERS:
                raise BenchError(
                    f"unknown planner library {prefix!r} in {text!r}; known: "
                    f"{', '.join(OUR_PLANNERS)}, " + ", ".join(f"{p}:NAME" for p in PEERS)
                )
            if not name:
                raise BenchError(f"planner {text!r}: missing the name after {prefix}:")
            return cls(prefix, name)
        return cls("ours", text)

    def __str__(self) -> str:
        return self.name if self.library == "ours" else f"{self.library}:{self.name}"


@dataclass(frozen=True)
class RunSpec:
    """One run: a planner on a problem configuration with a seed (and a user for IRRT)."""

    problem: ProblemConfig
    planner: PlannerId
    seed: int
    time_limit: float
    user: str = ""
    iteration_limit: int | None = None
    threads: int = 1

    @property
    def label(self) -> str:
        """``irrt:novice``, ``rrt``, ``ompl:RRT``..."""
        return f"{self.planner}:{self.user}" if self.user else str(self.planner)

    @property
    def key(self) -> str:
        """A file-name-safe unique key of the run in its campaign."""
        raw = f"{self.problem.id}__{self.label}__s{self.seed}"
        return re.sub(r"[^A-Za-z0-9_.=-]+", "-", raw)

    def to_dict(self) -> dict[str, Any]:
        return {
            "problem": self.problem.name,
            "parameters": self.problem.parameter_dict,
            "planner": str(self.planner),
            "seed": self.seed,
            "time_limit": self.time_limit,
            "user": self.user,
            "iteration_limit": self.iteration_limit,
            "threads": self.threads,
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RunSpec:
        return cls(
            ProblemConfig(data["problem"], tuple(sorted(data.get("parameters", {}).items()))),
            PlannerId.parse(data["planner"]),
            int(data["seed"]),
            float(data["time_limit"]),
            data.get("user", ""),
            data.get("iteration_limit"),
            int(data.get("threads", 1)),
        )


def parse_seeds(text: str) -> list[int]:
    """``"0:30"`` → 0 … 29; ``"1,5,9"`` → [1, 5, 9]."""
    text = text.strip()
    try:
        if ":" in text:
            a, b = (int(x) for x in text.split(":"))
            seeds = list(range(a, b))
        else:
            seeds = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise BenchError(f"--seeds expects A:B or a comma list of integers, got {text!r}") from None
    if not seeds:
        raise BenchError(f"--seeds {text!r} selects no seed")
    if min(seeds) < 0:
        raise BenchError(f"--seeds {text!r}: seeds must be integers >= 0")
    return seeds


def parse_time_limits(text: str) -> tuple[float | None, dict[str, float]]:
    """``"20,silencer=60"`` → (20.0, {"silencer": 60.0})."""
    default, per_problem = None, {}
    for item in (x.strip() for x in str(text).split(",")):
        if not item:
            continue
        key, sep, value = item.rpartition("=")
        try:
            seconds = float(value)
        except ValueError:
            raise BenchError(f"--time-limit: bad number in {item!r}") from None
        if not seconds > 0:
            raise BenchError(f"--time-limit must be > 0 seconds, got {item!r}")
        if sep:
            per_problem[key] = seconds
        else:
            default = seconds
    return default, per_problem


@dataclass
class CampaignConfig:
    """Everything that decides a campaign's runs and their results.

    Attributes:
        problems: problem configurations (after sweeps).
        planners: planner ids.
        users: simulated-user levels of ``irrt``.
        seeds: seeds of every (problem, planner, user).
        time_limit: default time limit (s) of a run.
        time_limits: per problem name or configuration id (s), overriding ``time_limit``.
        iteration_limit: optional iteration limit (ours: samples; OMPL: planner loop
            iterations; HPP: ``maxIterations``) — with it, our planners' results do not
            depend on timing.
        threads: threads of each run's batched collision calls (1: one core per run, as
            the peers).
    """

    problems: list[ProblemConfig]
    planners: list[PlannerId]
    users: list[str] = field(default_factory=lambda: list(USERS))
    seeds: list[int] = field(default_factory=lambda: list(range(20)))
    time_limit: float = 20.0
    time_limits: dict[str, float] = field(default_factory=dict)
    iteration_limit: int | None = None
    threads: int = 1

    def limit_for(self, problem: ProblemConfig) -> float:
        for key in (problem.id, problem.name):
            if key in self.time_limits:
                return self.time_limits[key]
        return self.time_limit

    def runs(self) -> list[RunSpec]:
        """Every run, seed-major then problem, planner, user: a campaign cut short has
        every configuration with its first seeds."""
        runs = []
        for seed in self.seeds:
            for problem in self.problems:
                limit = self.limit_for(problem)
                for planner in self.planners:
                    users = (
                        self.users if planner.library == "ours" and planner.name in GUIDED else [""]
                    )
                    for user in users:
                        runs.append(
                            RunSpec(
                                problem,
                                planner,
                                seed,
                                limit,
                                user,
                                self.iteration_limit,
                                self.threads,
                            )
                        )
        return runs

    def to_dict(self) -> dict[str, Any]:
        data = asdict(self)
        data["problems"] = [p.id for p in self.problems]
        data["planners"] = [str(p) for p in self.planners]
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> CampaignConfig:
        return cls(
            problems=[ProblemConfig.parse(p) for p in data["problems"]],
            planners=[PlannerId.parse(p) for p in data["planners"]],
            users=list(data["users"]),
            seeds=[int(s) for s in data["seeds"]],
            time_limit=float(data["time_limit"]),
            time_limits={k: float(v) for k, v in data.get("time_limits", {}).items()},
            iteration_limit=data.get("iteration_limit"),
            threads=int(data.get("threads", 1)),
        )

    def fingerprint(self) -> str:
        return hashlib.sha1(json.dumps(self.to_dict(), sort_keys=True).encode()).hexdigest()[:12]

    def differences(self, other: CampaignConfig) -> list[str]:
        """Human-readable differences with ``other`` (empty if the same campaign)."""
        mine, theirs = self.to_dict(), other.to_dict()
        return [
            f"{key}: {theirs.get(key)!r} there, {mine.get(key)!r} here"
            for key in sorted(set(mine) | set(theirs))
            if mine.get(key) != theirs.get(key)
        ]
