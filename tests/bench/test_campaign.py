"""The campaign runner: resumability, foreign output folders, missing peers, Dask = local."""

from __future__ import annotations

import importlib.util
import json
import os
import re

import pytest

from hpp_irrt.bench import Campaign, CampaignConfig, ProblemConfig
from hpp_irrt.bench.executors import DaskExecutor
from hpp_irrt.bench.spec import BenchError

from .conftest import local_options, small_config

#: Figures of a run that must not depend on the executor (timing-free with an iteration limit).
DETERMINISTIC = (
    "status",
    "solved",
    "iterations",
    "nodes",
    "collision_checks",
    "path_length_before_shortcut",
    "path_length",
    "recheck",
)


def test_resumable_skips_finished_runs(tmp_path, monkeypatch):
    monkeypatch.setenv("HPP_IRRT_COMMIT", "first00")
    campaign = Campaign(small_config(), local_options(tmp_path))
    first = campaign.run()
    assert (first.total, first.already_done, first.executed) == (2, 0, 2)
    results = {r.key: r for r in campaign.results()}
    assert all(r.solved and r.recheck == "collision free" for r in results.values())
    again = Campaign(small_config(), local_options(tmp_path)).run()
    assert (again.already_done, again.executed) == (2, 0)
    # a lost run file is run again, the other one is kept
    key = sorted(results)[0]
    (tmp_path / "runs" / f"{key}.json").unlink()
    monkeypatch.setenv("HPP_IRRT_COMMIT", "later00")  # the code changed between sessions
    third = Campaign(small_config(), local_options(tmp_path)).run()
    assert (third.already_done, third.executed) == (1, 1)
    assert (tmp_path / "results.csv").read_text().count("\n") == 3  # header + 2 runs
    # each run carries the commit of the session that ran it; a session that ran nothing
    # (the second) is not recorded
    commits = {r.key: r.commit for r in Campaign(small_config(), local_options(tmp_path)).results()}
    assert commits[key] == "later00" and commits[sorted(results)[1]] == "first00"
    sessions = json.loads((tmp_path / "machine.json").read_text())
    assert [s["commit"] for s in sessions] == ["first00", "later00"]


def test_folder_of_another_campaign_is_refused(tmp_path):
    Campaign(small_config(seeds=(0,)), local_options(tmp_path)).check_folder()
    other = small_config(seeds=(0,))
    other.time_limit = 5.0
    with pytest.raises(BenchError) as err:
        Campaign(other, local_options(tmp_path)).run()
    message = str(err.value)
    assert "another campaign configuration" in message and "time_limit" in message
    assert str(tmp_path) in message


def test_output_folder_that_is_a_file_is_refused(tmp_path):
    file = tmp_path / "results"
    file.write_text("a file")
    with pytest.raises(BenchError, match="is a file, not a campaign folder"):
        Campaign(small_config(seeds=(0,)), local_options(file)).run()
    assert file.read_text() == "a file"


def test_missing_peers_are_skipped_and_the_rest_runs(tmp_path, no_peers):
    config = small_config(planners=("rrt", "ompl:RRT", "hpp:BiRRTPlanner"), seeds=(0,))
    summary = Campaign(config, local_options(tmp_path)).run()
    assert summary.executed == 1
    assert set(summary.skipped) == {"ompl:RRT", "hpp:BiRRTPlanner"}
    assert "hpp-irrt[bench]" in summary.skipped["ompl:RRT"]
    assert "--hpp-python" in summary.skipped["hpp:BiRRTPlanner"]
    assert "hpp-irrt[hpp]" in summary.skipped["hpp:BiRRTPlanner"]
    peers = json.loads((tmp_path / "peers.json").read_text())
    assert set(peers["skipped"]) == {"ompl:RRT", "hpp:BiRRTPlanner"}


def test_dask_local_cluster_gives_the_same_results_as_local(tmp_path, monkeypatch):
    pytest.importorskip("dask.distributed")
    config = small_config(planners=("rrt", "rrtconnect"), seeds=(3,))
    local = Campaign(config, local_options(tmp_path / "local"))
    local.run()
    # the README's executor: a LocalCluster of single-threaded worker *processes*
    options = local_options(tmp_path / "dask")
    options.executor = "dask"
    assert options.dask_processes
    worker_pids: list[int] = []
    map_unordered = DaskExecutor.map_unordered

    def spy(self, task, items, execution):
        worker_pids.extend(self.client.run(os.getpid).values())
        yield from map_unordered(self, task, items, execution)

    monkeypatch.setattr(DaskExecutor, "map_unordered", spy)
    dask = Campaign(config, options)
    dask.run()
    assert len(worker_pids) == 2 and os.getpid() not in worker_pids  # ran in Dask's workers
    a = {r.key: r for r in local.results()}
    b = {r.key: r for r in dask.results()}
    assert set(a) == set(b) and len(a) == 2
    for key in a:
        for name in DETERMINISTIC:
            assert getattr(a[key], name) == getattr(b[key], name), (key, name)
        assert a[key].path == b[key].path


def test_report_and_exports_are_written(tmp_path):
    pytest.importorskip("matplotlib")
    config = CampaignConfig(
        [ProblemConfig("easy")], small_config().planners, seeds=[0], iteration_limit=4000
    )
    options = local_options(tmp_path)
    options.report = tmp_path / "README.md"
    summary = Campaign(config, options).run()
    text = summary.report.read_text()
    for heading in ("## Machine", "## Key ratios", "## Success rates", "## Re-check"):
        assert heading in text
    assert re.search(r"sessions \(hpp-irrt commit\) \| \d{4}-\d\d-\d\d [\d:]+ \(`\w+`\)", text)
    assert re.search(rf"runs per hpp-irrt commit \| `\w+`: {summary.total} \(ours\) \|", text)
    if importlib.util.find_spec("pyarrow") is not None:  # Parquet needs pyarrow (test extra)
        pd = pytest.importorskip("pandas")
        assert len(pd.read_parquet(tmp_path / "results.parquet")) == summary.total
    assert list((tmp_path / "plots").glob("*.png"))


def test_a_report_rewritten_without_a_peer_keeps_its_recorded_runs_and_versions(tmp_path, no_peers):
    """`--report-only` without `--hpp-python`: HPP cannot run now, but its runs are in the
    folder; the report and peers.json keep them as run (with the versions recorded when they
    ran), not as skipped."""
    import dataclasses

    from hpp_irrt.bench.results import RunStore

    from .conftest import make_result

    config = small_config(planners=("rrt", "hpp:BiRRTPlanner"), seeds=(0,))
    Campaign(config, local_options(tmp_path)).run()
    spec = next(r for r in config.runs() if str(r.planner) == "hpp:BiRRTPlanner")
    RunStore(tmp_path).save(
        dataclasses.replace(make_result("easy", "hpp:BiRRTPlanner", 0, True), key=spec.key)
    )
    hpp = {"versions": {"hpp-core": "9.0.2"}, "planners": ["BiRRTPlanner"]}
    (tmp_path / "peers.json").write_text(json.dumps({"skipped": {}, "versions": {"hpp": hpp}}))
    summary = Campaign(config, local_options(tmp_path, report=None)).run()
    assert summary.executed == 0 and "hpp:BiRRTPlanner" not in summary.skipped
    peers = json.loads((tmp_path / "peers.json").read_text())
    assert peers["versions"]["hpp"] == hpp and "hpp:BiRRTPlanner" not in peers["skipped"]
    text = (tmp_path / "README.md").read_text()
    assert "| HPP venv | hpp-core 9.0.2 |" in text
    assert "**Skipped** `hpp:BiRRTPlanner`" not in text
