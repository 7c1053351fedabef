"""One run in its own process: hung and crashing workers become rows with their reason."""

from __future__ import annotations

import json
import sys
from dataclasses import asdict

import pytest

from hpp_irrt.bench import execute
from hpp_irrt.bench.execute import ExecutionOptions, execute_run
from hpp_irrt.bench.spec import PlannerId, ProblemConfig, RunSpec
from hpp_irrt.devices import DEXTERITIES

from .conftest import assert_solved_on_the_problem

SPEC = RunSpec(ProblemConfig("easy"), PlannerId("ours", "rrt"), seed=0, time_limit=0.5)


def _fake_worker(monkeypatch, code: str) -> None:
    def command(spec, folder, options):
        return [sys.executable, "-c", code], {}

    monkeypatch.setattr(execute, "worker_command", command)


def test_hung_worker_is_killed_by_the_outside_limit(monkeypatch):
    # the worker and a child of it both hang: the whole process group must go
    _fake_worker(
        monkeypatch,
        "import subprocess, sys, time; subprocess.Popen([sys.executable, '-c', "
        "'import time; time.sleep(60)']); time.sleep(60)",
    )
    options = ExecutionOptions(grace_seconds=1.0, grace_factor=0.0)
    row = execute_run(SPEC.to_dict(), vars(options))
    assert row["status"] == "killed" and not row["solved"]
    assert "killed by the outside time limit" in row["failure"]
    assert row["wall_time"] < 20


def test_crashing_worker_is_recorded_with_its_signal(monkeypatch):
    _fake_worker(monkeypatch, "import os, sys; sys.stderr.write('boom\\n'); os.abort()")
    row = execute_run(SPEC.to_dict(), {})
    assert row["status"] == "failed"
    assert "SIGABRT" in row["failure"] and "boom" in row["failure"]


def test_worker_exception_is_recorded(monkeypatch):
    spec = RunSpec(ProblemConfig("easy"), PlannerId("ours", "nosuch"), seed=0, time_limit=1.0)
    row = execute_run(spec.to_dict(), {})
    assert row["status"] == "failed"
    assert "unknown planner" in row["failure"] and "rrtconnect" in row["failure"]


def test_missing_hpp_is_a_clear_failure(monkeypatch):
    monkeypatch.delenv("HPP_IRRT_HPP_PYTHON", raising=False)
    spec = RunSpec(ProblemConfig("easy"), PlannerId("hpp", "BiRRTPlanner"), 0, 1.0)
    row = execute_run(spec.to_dict(), {"hpp_python": None})
    assert row["status"] == "failed" and "HPP is not available" in row["failure"]


def test_ompl_run_on_the_same_problem():
    pytest.importorskip("ompl.geometric")
    spec = RunSpec(ProblemConfig("easy"), PlannerId("ompl", "RRTConnect"), 0, 10.0)
    row = execute_run(spec.to_dict(), {})
    assert_solved_on_the_problem(row)
    assert row["collision_checks"] > 0 and row["nodes"] > 0
    assert row["path_length"] <= row["path_length_before_shortcut"] + 1e-9
    # easy validates continuously: OMPL runs margin-free at its resolution, not certified
    checked = (row["validation"], row["resolution"], row["security_margin"], row["certified"])
    assert checked == ("discretized", 0.01, 0.0, False)


def test_an_irrt_row_records_every_parameter_of_its_simulated_user():
    spec = RunSpec(ProblemConfig("easy"), PlannerId("ours", "irrt"), 0, 5.0, user="expert")
    row = execute_run(spec.to_dict(), {})
    assert row["status"] == "solved", row.get("failure")
    extra = row["extra"] if isinstance(row["extra"], dict) else json.loads(row["extra"])
    assert extra["user"] == asdict(DEXTERITIES["expert"])
    assert extra["user"]["wait"] == 0.1 and extra["user"]["recovery"] == 1.0
