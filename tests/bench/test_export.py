"""The OMPL benchmark log is read back by OMPL's own reader into a Planner Arena database."""

from __future__ import annotations

import sqlite3

import pytest

from hpp_irrt.bench.export import write_ompl_logs
from hpp_irrt.bench.spec import CampaignConfig, PlannerId, ProblemConfig

from .conftest import make_result


def test_log_is_read_by_ompl_tools(tmp_path):
    tools = pytest.importorskip("ompl.tools")
    assert hasattr(tools, "readBenchmarkLog")
    problems = [ProblemConfig.parse("hole:hole_size=0.3"), ProblemConfig("easy")]
    labels = ["irrt:novice", "rrt", "ompl:RRT", "hpp:BiRRTPlanner"]
    results = [
        make_result(p.id, label, seed, solved=seed % 2 == 0)
        for p in problems
        for label in labels
        for seed in range(3)
    ]
    config = CampaignConfig(problems, [PlannerId.parse("rrt")], seeds=[0, 1, 2], time_limit=5)
    logs, db = write_ompl_logs(results, config, tmp_path)
    assert len(logs) == 2 and db is not None and db.exists()
    with sqlite3.connect(db) as conn:
        experiments = conn.execute("SELECT name, timelimit, runcount FROM experiments").fetchall()
        assert sorted(e[0] for e in experiments) == ["easy", "hole:hole_size=0.3"]
        assert all(e[1] == 5.0 and e[2] == 3 for e in experiments)
        planners = {row[0] for row in conn.execute("SELECT name FROM plannerConfigs")}
        assert planners == {
            "hpp-irrt_irrt_novice",
            "hpp-irrt_rrt",
            "ompl_RRT",
            "hpp_BiRRTPlanner",
        }
        runs = conn.execute("SELECT COUNT(*), SUM(solved) FROM runs").fetchone()
        assert runs == (24, 16)
        columns = {row[1] for row in conn.execute("PRAGMA table_info(runs)")}
        assert {"time", "solved", "correct_solution", "status", "graph_states"} <= columns
        hole_size = conn.execute(
            "SELECT hole_size FROM experiments WHERE name = 'hole:hole_size=0.3'"
        ).fetchone()
        assert hole_size == (0.3,)
