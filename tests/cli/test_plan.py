"""``hpp-irrt plan``: the run record anyone can re-check, outputs checked before the work and
never lost after it, the figures printed, Ctrl-C."""

from __future__ import annotations

import json
import re
import shutil

import pytest

import hpp_irrt.run
from hpp_irrt.cli.common import EXIT_INTERRUPTED, EXIT_OUTPUT_MOVED
from hpp_irrt.records import FORMAT, Record

from .conftest import independent_recheck, run_cli


@pytest.mark.parametrize("name", ["hole", "apartment", "apartment_2d"])
def test_plan_writes_a_record_anyone_can_recheck(tmp_path, capsys, name):
    out = tmp_path / "run.json"
    code, printed, _ = run_cli(
        capsys, "plan", "--problem", name, "--seed", "1", "--time-limit", "30", "--json", out
    )
    assert code == 0
    assert f"wrote {out}" in printed
    record = json.loads(out.read_text())
    assert record["format"] == FORMAT and record["kind"] == "run" and record["solved"]
    assert record["problem"]["name"] == name
    assert record["robot_urdf"].startswith("/")
    assert all(u.startswith("/") for u in record["scene_urdfs"])
    assert independent_recheck(record) > 100


def test_summary_gives_planning_shortcut_and_wall_time(tmp_path, capsys):
    code, printed, _ = run_cli(capsys, "plan", "--problem", "easy", "--time-limit", "10")
    assert code == 0
    figures = dict(re.findall(r"(planning time|shortcut time|wall time) ([\d.]+) s", printed))
    assert set(figures) == {"planning time", "shortcut time", "wall time"}
    planning, shortcut, wall = (float(figures[k]) for k in sorted(figures))
    assert wall >= planning + shortcut > 0


def test_generated_scene_is_written_next_to_the_record(tmp_path, capsys, monkeypatch):
    cache = tmp_path / "cache"
    monkeypatch.setenv("HPP_IRRT_CACHE", str(cache))
    out = tmp_path / "records" / "run.json"
    out.parent.mkdir()
    code, _, _ = run_cli(
        capsys, "plan", "--problem", "hole", "--seed", "1", "--time-limit", "30", "--json", out
    )
    assert code == 0
    assert list((cache / "scenes").glob("wall_with_hole_*.urdf"))  # generated there
    (scene,) = Record.read(out).scene_urdfs
    assert scene.startswith(str(out.parent / "run.wall_with_hole_")) and scene.endswith(".urdf")
    shutil.rmtree(cache)  # caches vanish: the record does not depend on it
    assert independent_recheck(json.loads(out.read_text())) > 100


def test_plan_html(tmp_path, capsys):
    out = tmp_path / "replay.html"
    code, printed, _ = run_cli(capsys, "plan", "--problem", "easy", "--html", out)
    assert code == 0 and f"wrote {out}" in printed
    html = out.read_text()
    assert len(html) > 100_000 and "<html" in html.lower()


def test_outputs_are_checked_before_planning(tmp_path, capsys, monkeypatch):
    def no_planning(*args, **kwargs):
        raise AssertionError("planning ran although an output is bad")

    monkeypatch.setattr(hpp_irrt.run, "plan", no_planning)
    a_file = tmp_path / "file.txt"
    a_file.write_text("")
    for option, value, message in [
        ("--json", tmp_path / "missing" / "run.json", "missing does not exist"),
        ("--html", a_file / "run.html", "file.txt is not a directory"),
        ("--json", tmp_path, "is a directory; give a file name"),
    ]:
        code, printed, err = run_cli(capsys, "plan", "--problem", "easy", option, value)
        assert code == 2, (option, value)
        assert err.startswith(f"error: {option} {value}") and message in err
        assert len(err.strip().splitlines()) == 1 and printed == ""


def test_a_failing_write_keeps_the_finished_record(tmp_path, capsys, caplog, monkeypatch):
    folder = tmp_path / "out"
    folder.mkdir()
    target = folder / "run.json"
    plan = hpp_irrt.run.plan

    def plan_then_lose_the_folder(*args, **kwargs):
        result = plan(*args, **kwargs)
        folder.rmdir()  # the folder vanishes while the planner runs
        return result

    monkeypatch.setattr(hpp_irrt.run, "plan", plan_then_lose_the_folder)
    code, printed, _ = run_cli(capsys, "plan", "--problem", "easy", "--json", target)
    assert code == EXIT_OUTPUT_MOVED
    moved = re.search(r"wrote (\S+) \(instead of " + re.escape(str(target)) + r"\)", printed)
    assert moved, printed
    assert f"could not write --json {target}" in caplog.text and moved.group(1) in caplog.text
    assert Record.read(moved.group(1)).solved


def test_ctrl_c_keeps_the_tree_writes_the_record_and_exits_130(tmp_path, capsys, monkeypatch):
    plan = hpp_irrt.run.plan

    def interrupted_plan(problem, planner, seed, time_limit, shortcut=None, callback=None):
        def press_ctrl_c(p):
            if p.stats.steps >= 3:
                raise KeyboardInterrupt

        return plan(problem, planner, seed, time_limit, shortcut, press_ctrl_c)

    monkeypatch.setattr(hpp_irrt.run, "plan", interrupted_plan)
    out = tmp_path / "run.json"
    code, printed, _ = run_cli(
        capsys, "plan", "--problem", "hole", "--param", "hole_size=0.3", "--json", out
    )
    assert code == EXIT_INTERRUPTED
    record = Record.read(out)
    assert record.termination == "KeyboardInterrupt" and record.nodes > 1
    assert "solved False" in printed
