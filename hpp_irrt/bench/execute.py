"""Execute one run in its own process, with the time limit enforced from outside.

:func:`execute_run` is what the executors (local threads, Dask workers) call: it starts the
worker process (:mod:`hpp_irrt.bench.worker` for ours and OMPL, the HPP interpreter running
:mod:`~hpp_irrt.bench.peers.hpp_worker` for HPP), waits at most ``time_limit × (1 +
grace_factor) + grace_seconds``, kills the whole process group if it is still there (a hung
or runaway worker, an IRRT session with its device process), and turns what it got into a
:class:`~hpp_irrt.records.RunResult`: figures, path lengths in hpp-irrt's metric, and the
re-check verdict of the final path (:mod:`.recheck`). It never raises for a bad run: a
crash, a hang or an exception is a row with its reason.
"""

from __future__ import annotations

import json
import logging
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..records import RunResult
from . import fairness
from .peers import hpp_peer
from .recheck import Verdict, _problem, recheck
from .spec import RunSpec

log = logging.getLogger(__name__)


@dataclass
class ExecutionOptions:
    """How runs are executed.

    Attributes:
        hpp_python: the HPP interpreter (``None``: ``$HPP_IRRT_HPP_PYTHON``).
        grace_seconds: slack of the outside time limit beyond the run's own (process start,
            problem loading, path shortcut), s.
        grace_factor: further slack, as a fraction of the run's time limit.
        python: interpreter of our worker (default: the current one).
        keep_stderr: characters of the worker's standard error kept with the result.
    """

    hpp_python: str | None = None
    grace_seconds: float = 60.0
    grace_factor: float = 0.5
    python: str | None = None
    keep_stderr: int = 4000

    def outside_limit(self, spec: RunSpec) -> float:
        return spec.time_limit * (1.0 + self.grace_factor) + self.grace_seconds


def worker_command(
    spec: RunSpec, folder: Path, options: ExecutionOptions
) -> tuple[list[str], dict]:
    """The command line and environment of the worker of ``spec`` (files in ``folder``)."""
    result = folder / "result.json"
    env = dict(os.environ)
    env["OMP_NUM_THREADS"] = str(spec.threads)
    if spec.planner.library == "hpp":
        from ..problem import load_problem

        python = hpp_peer.interpreter(options.hpp_python)
        ok, reason = hpp_peer.available(python)
        if not ok:
            raise RuntimeError(f"HPP is not available: {reason}")
        problem = load_problem(spec.problem.name, spec.problem.parameter_dict or None)
        job = hpp_peer.write_job(
            problem,
            folder,
            spec.planner.name,
            spec.seed,
            spec.time_limit,
            spec.iteration_limit,
        )
        env = dict(hpp_peer.environment(python))
        env["OMP_NUM_THREADS"] = str(spec.threads)
        return hpp_peer.command(python, job, result), env
    file = folder / "spec.json"
    file.write_text(json.dumps(spec.to_dict()))
    python = options.python or sys.executable
    return [python, "-m", "hpp_irrt.bench.worker", str(file), str(result)], env


def _kill(process: subprocess.Popen) -> None:
    """Kill the worker's process group (it leads its own session)."""
    try:
        os.killpg(process.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        if process.poll() is None:
            process.kill()
    process.wait()


def _describe_exit(code: int) -> str:
    if code < 0:
        try:
            return f"killed by signal {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"exit code {code}"


def _length(spec: RunSpec, waypoints) -> float | None:
    if not waypoints:
        return None
    from ..steering.path import Path as CPath

    problem, _ = _problem(spec.problem.name, spec.problem.parameters)
    return CPath(problem.space, np.asarray(waypoints, dtype=float)).length


def execute_run(spec_data: dict[str, Any], options_data: dict[str, Any] | None = None) -> dict:
    """Run ``spec_data`` (a :meth:`RunSpec.to_dict`) in a worker process; returns the
    :class:`RunResult` as a dict (plain data, for Dask)."""
    spec = RunSpec.from_dict(spec_data)
    options = ExecutionOptions(**(options_data or {}))
    start = time.perf_counter()
    load = os.getloadavg()[0]  # others' load on the machine distorts times: keep a trace
    data: dict[str, Any] = {}
    status, failure, stderr = "failed", "", ""
    with tempfile.TemporaryDirectory(prefix=f"hpp-irrt-{spec.key[:40]}-") as tmp:
        folder = Path(tmp)
        try:
            cmd, env = worker_command(spec, folder, options)
        except Exception as exc:  # noqa: BLE001 - recorded as the run's failure
            cmd, failure = None, f"could not start: {exc}"
        if cmd is not None:
            err_file = folder / "stderr.txt"
            limit = options.outside_limit(spec)
            with open(err_file, "w") as err:
                process = subprocess.Popen(
                    cmd,
                    stdin=subprocess.DEVNULL,
                    stdout=err,
                    stderr=err,
                    env=env,
                    start_new_session=True,  # its own process group: killed as a whole
                )
                try:
                    code = process.wait(timeout=limit)
                except subprocess.TimeoutExpired:
                    code = None
                _kill(process)  # the whole group: also what a finished worker left behind
            stderr = err_file.read_text(errors="replace")[-options.keep_stderr :]
            result_file = folder / "result.json"
            if code is None:
                status = "killed"
                failure = (
                    f"killed by the outside time limit after {limit:.0f} s (run limit "
                    f"{spec.time_limit:g} s + grace): the worker hung"
                )
            elif result_file.exists():
                data = json.loads(result_file.read_text())
                if "error" in data:
                    failure = f"error: {data['error']}"
                else:
                    status = "solved" if data.get("solved") else "unsolved"
                    failure = "" if data.get("solved") else str(data.get("termination") or "")
            else:
                last = (stderr.strip().splitlines() or [""])[-1]
                failure = f"worker crashed ({_describe_exit(code)}) without a result: {last}"
    wall = time.perf_counter() - start
    solved = status == "solved"
    waypoints = data.get("waypoints") if solved else None
    try:
        verdict = recheck(spec.problem.name, spec.problem.parameters, waypoints, data.get("dense"))
    except Exception as exc:  # noqa: BLE001 - a bad path must not lose the run
        log.exception("re-check of %s failed", spec.key)
        verdict = Verdict(f"re-check failed: {exc}")
    try:
        problem, _ = _problem(spec.problem.name, spec.problem.parameters)
        checked = fairness.effective(spec.planner.library, problem).columns()
    except Exception as exc:  # noqa: BLE001 - a problem that does not load: the run says why
        log.warning("validation of %s not recorded: %s", spec.key, exc)
        checked = {}
    t = data.get("time")
    checks = data.get("collision_checks")
    extra = dict(data.get("extra") or {})
    extra["load_at_start"] = round(load, 2)
    if stderr.strip() and status != "solved":
        extra["stderr_tail"] = stderr.strip()[-500:]
    figures = {
        **data,
        "solved": solved,
        "path_length_before_shortcut": (
            _length(spec, data.get("waypoints_before")) if solved else None
        ),
        "path_length": _length(spec, waypoints) if solved else None,
    }
    result = RunResult.from_figures(
        figures,
        key=spec.key,
        problem=spec.problem.name,
        config=spec.problem.id,
        parameters=json.dumps(spec.problem.parameter_dict, sort_keys=True),
        planner=str(spec.planner),
        library=spec.planner.library,
        user=spec.user,
        label=spec.label,
        seed=spec.seed,
        time_limit=spec.time_limit,
        iteration_limit=spec.iteration_limit,
        status=status,
        checks_per_second=(checks / t) if checks and t else None,
        failure=failure,
        recheck=verdict.verdict,
        recheck_samples=verdict.samples,
        recheck_depth=verdict.depth,
        wall_time=wall,
        host=socket.gethostname(),
        extra=json.dumps(extra, sort_keys=True),
        **checked,
        path=waypoints or [],
        path_before_shortcut=(data.get("waypoints_before") or []) if solved else [],
    )
    out = asdict(result)
    out["stderr"] = stderr
    return out
