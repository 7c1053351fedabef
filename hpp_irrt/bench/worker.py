"""One run of our planners or of OMPL, in a fresh process: ``python -m hpp_irrt.bench.worker``.

::

    python -m hpp_irrt.bench.worker SPEC.json RESULT.json

``SPEC.json`` is a :class:`~hpp_irrt.bench.spec.RunSpec` (``to_dict``); ``RESULT.json``
receives the run's figures and paths (the same fields as the HPP worker's, see
:mod:`hpp_irrt.bench.peers.hpp_worker`). Times are the planner's own (the solve, not the
process start or the problem loading). Each run computes on ``threads`` threads (default 1:
one core per run, as the peers). A fresh process per run gives each planner its own seed
(OMPL's generator can only be seeded before it is first used) and lets the runner kill a
hung run from outside.
"""

from __future__ import annotations

import json
import logging
import os
import sys
import traceback
from dataclasses import asdict
from typing import Any

import numpy as np

from ..problem import Problem, load_problem
from .spec import RunSpec

log = logging.getLogger(__name__)


def _as_list(Q: np.ndarray | None) -> list[list[float]] | None:
    return None if Q is None else np.asarray(Q).tolist()


def run_ours(spec: RunSpec, problem: Problem) -> dict[str, Any]:
    """Our RRT / RRT-Connect (``plan``'s steps, with the limits of ``spec``), or IRRT with a
    simulated user of level ``spec.user`` in an :class:`~hpp_irrt.session.InteractiveSession`."""
    import time

    from ..optimizers import RandomShortcut
    from ..planners import Extension
    from ..planners.termination import IterationLimit, TimeLimit
    from ..run import make_planner

    extra: dict[str, Any] = {}
    limit = IterationLimit(spec.iteration_limit) if spec.iteration_limit else None
    if spec.planner.name in ("irrt", "birrt"):
        from ..devices import make_device, problem_dexterity
        from ..planners import INTERACTIVE_PLANNERS
        from ..session import InteractiveSession, interaction_options

        dexterity = problem_dexterity(problem, spec.user)  # the preset with [guide]'s overrides
        device = make_device("simulated", problem, dexterity, spec.seed)
        options = interaction_options(
            problem, dexterity, INTERACTIVE_PLANNERS[spec.planner.name].Options
        )
        session = InteractiveSession(problem, device, options, seed=spec.seed)
        result = session.run(time_limit=spec.time_limit, termination=limit)
        solution, path, spent = result.solution, result.path, result.shortcut_time
        stats = result.device_stats
        extra = {
            k: stats.get(k)
            for k in (
                "loop_rate_hz",
                "period_p99_ms",
                "loop_cpu_share",
                "samples",
                "rejected",
                "disconnected",
            )
        }
        extra["outcomes"] = {
            e.name.lower(): int(n) for e, n in zip(Extension, result.planner.outcomes, strict=True)
        }
        # the simulated user's every parameter (scales; inf written as null by the JSON)
        extra["user"] = {
            k: (v if not isinstance(v, float) or np.isfinite(v) else None)
            for k, v in asdict(dexterity).items()
        }
    else:
        planner = make_planner(spec.planner.name, problem, spec.seed)
        condition = (
            TimeLimit(spec.time_limit) if limit is None else TimeLimit(spec.time_limit) | limit
        )
        solution = planner.solve(termination=condition)
        path, spent = solution.path, 0.0
        if path is not None:
            t0 = time.perf_counter()
            path = RandomShortcut(problem, None, spec.seed).optimize(
                path, solution.stats.collision_checks
            )
            spent = time.perf_counter() - t0
    st = solution.stats
    return {
        "solved": bool(solution.solved),
        "time": st.time,
        "iterations": st.iterations,
        "nodes": st.nodes,
        "collision_checks": st.collision_checks,
        "collision_seconds": st.collision_seconds,
        "termination": st.termination,
        "waypoints_before": _as_list(None if solution.path is None else solution.path.waypoints),
        "waypoints": _as_list(None if path is None else path.waypoints),
        "dense": None,
        "shortcut_time": spent,
        "extra": extra,
    }


def run_ompl(spec: RunSpec, problem: Problem) -> dict[str, Any]:
    """An OMPL geometric planner on the same problem (:mod:`.peers.ompl_peer`)."""
    from .peers import ompl_peer

    ompl_peer.seed_ompl(spec.seed)
    run = ompl_peer.OmplProblem(problem).solve(
        spec.planner.name, spec.time_limit, spec.iteration_limit
    )
    return {
        "solved": run.solved,
        "time": run.time,
        "iterations": run.iterations,
        "nodes": run.nodes,
        "collision_checks": run.collision_checks,
        "collision_seconds": None,
        "termination": run.termination,
        "waypoints_before": _as_list(run.waypoints_before),
        "waypoints": _as_list(run.waypoints),
        "dense": None,
        "shortcut_time": run.shortcut_time,
        "extra": {**run.extra, "ompl_version": ompl_peer.version()},
    }


def run(spec: RunSpec) -> dict[str, Any]:
    problem = load_problem(spec.problem.name, spec.problem.parameter_dict or None)
    problem.checker.threads = max(1, min(spec.threads, problem.checker.n_threads))
    if spec.planner.library == "ours":
        return run_ours(spec, problem)
    if spec.planner.library == "ompl":
        return run_ompl(spec, problem)
    raise ValueError(f"this worker runs our planners and OMPL's, not {spec.planner}")


def main(argv: list[str]) -> int:
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    if len(argv) != 2:
        sys.stderr.write("usage: python -m hpp_irrt.bench.worker SPEC.json RESULT.json\n")
        return 2
    with open(argv[0]) as f:
        spec = RunSpec.from_dict(json.load(f))
    try:
        result = run(spec)
    except Exception:  # noqa: BLE001 - the runner records the reason
        log.exception("run %s failed", spec.key)
        result = {"error": traceback.format_exc(limit=4).strip().splitlines()[-1]}
    tmp = argv[1] + ".tmp"
    with open(tmp, "w") as f:
        json.dump(result, f)
    os.replace(tmp, argv[1])
    return 0


if __name__ == "__main__":
    code = main(sys.argv[1:])
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)  # skip teardown: OMPL's bindings report leaks at exit, noise in the logs
