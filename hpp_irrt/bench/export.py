"""OMPL benchmark logs of a campaign, and the Planner Arena database built from them.

One log per problem configuration (an OMPL *experiment*), in the text format written by
``ompl::tools::Benchmark::saveResultsToFile`` and read by ``ompl.tools.readBenchmarkLog``
— the one Planner Arena (http://plannerarena.org) and OMPL's ``ompl_benchmark_statistics``
take. Every planner of the campaign is one planner of the log (``hpp-irrt_irrt_novice``,
``ompl_RRT``, ``hpp_BiRRTPlanner``), one run per seed, with OMPL's usual properties
(``time``, ``solved``, ``status``, ``solution length``, ``simplified solution length``,
``graph states``…) plus ``correct solution`` — the verdict of our dense re-check — and
``collision checks``, ``iterations``, ``seed``.
"""

from __future__ import annotations

import logging
import socket
from collections import defaultdict
from datetime import datetime
from pathlib import Path

from .machine import cpu_model
from .recheck import COLLISION_FREE
from .results import RunResult
from .spec import CampaignConfig, ProblemConfig

log = logging.getLogger(__name__)

#: OMPL's ``ompl::base::PlannerStatus`` names, in enum order (the ``status`` property).
STATUS_ENUM = [
    "Unknown status",
    "Invalid start",
    "Invalid goal",
    "Unrecognized goal type",
    "Timeout",
    "Approximate solution",
    "Exact solution",
    "Crash",
    "Abort",
    "Infeasible",
]
_STATUS = {"solved": 6, "unsolved": 4, "failed": 7, "killed": 8}

#: (property, type, value of a run) in log order.
PROPERTIES = [
    ("time", "REAL", lambda r: r.time if r.time is not None else r.time_limit),
    ("solved", "BOOLEAN", lambda r: int(r.solved)),
    ("correct solution", "BOOLEAN", lambda r: int(r.solved and r.recheck == COLLISION_FREE)),
    ("approximate solution", "BOOLEAN", lambda r: 0),
    ("status", "ENUM", lambda r: _STATUS.get(r.status, 0)),
    ("solution length", "REAL", lambda r: r.path_length_before_shortcut),
    ("simplified solution length", "REAL", lambda r: r.path_length),
    ("simplification time", "REAL", lambda r: r.shortcut_time if r.solved else None),
    ("graph states", "INTEGER", lambda r: r.nodes),
    ("collision checks", "INTEGER", lambda r: r.collision_checks),
    ("iterations", "INTEGER", lambda r: r.iterations),
    ("recheck penetration depth", "REAL", lambda r: r.recheck_depth if r.solved else None),
    ("seed", "INTEGER", lambda r: r.seed),
]


def arena_name(result: RunResult) -> str:
    """Planner name in the log: ``hpp-irrt_irrt_novice``, ``ompl_RRT``, ``hpp_BiRRTPlanner``."""
    library = "hpp-irrt" if result.library == "ours" else result.library
    name = result.planner.split(":", 1)[-1]
    return "_".join(x for x in (library, name, result.user) if x)


def _value(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.9g}"
    return str(value)


def experiment_log(
    problem: ProblemConfig, runs: list[RunResult], time_limit: float, version: str
) -> str:
    """The OMPL log text of one problem configuration's runs."""
    by_planner: dict[str, list[RunResult]] = defaultdict(list)
    for r in sorted(runs, key=lambda r: (arena_name(r), r.seed)):
        by_planner[arena_name(r)].append(r)
    counts = {len(v) for v in by_planner.values()}
    lines = [
        f"hpp-irrt version {version}",
        f"Experiment {problem.id.replace(' ', '_')}",
        f"{len(problem.parameters)} experiment properties",
    ]
    for key, value in problem.parameters:
        kind = (
            "REAL" if isinstance(value, float) else "INTEGER" if isinstance(value, int) else "TEXT"
        )
        lines.append(f"{key} {kind} = {value}")
    lines += [
        f"Running on {socket.gethostname()}",
        f"Starting at {datetime.now().strftime('%Y-%m-%d %H:%M:%S')}",
        "<<<|",
        f"hpp-irrt benchmark campaign: problem {problem.id}, each run in its own process, "
        "paths re-checked densely without margin (correct solution)",
        "|>>>",
        "<<<|",
        cpu_model(),
        "|>>>",
        "0 is the random seed",
        f"{time_limit:g} seconds per run",
        "0 MB per run",
        f"{max(counts) if counts else 0} runs per planner",
        f"{sum(r.wall_time for r in runs):.3f} seconds spent to collect the data",
        "1 enum types",
        "status|" + "|".join(STATUS_ENUM),
        f"{len(by_planner)} planners",
    ]
    for name, planner_runs in by_planner.items():
        lines += [name, "0 common properties", f"{len(PROPERTIES)} properties for each run"]
        lines += [f"{prop} {kind}" for prop, kind, _ in PROPERTIES]
        lines.append(f"{len(planner_runs)} runs")
        for r in planner_runs:
            lines.append("".join(f"{_value(get(r))}; " for _, _, get in PROPERTIES))
        lines.append(".")
    return "\n".join(lines) + "\n"


def write_ompl_logs(
    results: list[RunResult], config: CampaignConfig, folder: str | Path
) -> tuple[list[Path], Path | None]:
    """``folder/ompl/<configuration>.log`` per problem configuration, and
    ``folder/planner_arena.db`` built by ``ompl.tools.readBenchmarkLog`` (if ompl is there)."""
    from .. import __version__

    folder = Path(folder)
    out = folder / "ompl"
    out.mkdir(parents=True, exist_ok=True)
    logs = []
    for problem in config.problems:
        runs = [r for r in results if r.config == problem.id]
        if not runs:
            continue
        file = out / (problem.id.replace(":", "_").replace("=", "-") + ".log")
        file.write_text(experiment_log(problem, runs, config.limit_for(problem), __version__))
        logs.append(file)
    db = folder / "planner_arena.db"
    try:
        from ompl.tools import readBenchmarkLog
    except ImportError:
        log.warning("no Planner Arena database: ompl is not importable")
        return logs, None
    if db.exists():
        db.unlink()
    import contextlib
    import io

    with contextlib.redirect_stdout(io.StringIO()):  # it prints one line per planner
        readBenchmarkLog(str(db), [str(f) for f in logs], False)
    return logs, db
