"""``hpp-irrt bench``: a tiny campaign from the command line, and its output folder checked."""

from __future__ import annotations

from .conftest import run_cli


def test_a_tiny_campaign_writes_its_table(tmp_path, capsys):
    out = tmp_path / "campaign"
    argv = ["bench", "--problems", "easy", "--planners", "rrt", "--seeds", "0:2"]
    argv += ["--iteration-limit", "2000", "--executor", "local", "--out", out, "--no-report", "-q"]
    code, printed, err = run_cli(capsys, *argv)
    assert code == 0, err
    assert "2 runs: 0 done before, 2 run now" in printed
    assert (out / "results.csv").read_text().count("\n") == 3  # header + 2 runs
    code, printed, _ = run_cli(capsys, *argv)  # again: nothing to run
    assert code == 0 and "2 runs: 2 done before, 0 run now" in printed


def test_report_in_a_missing_folder_is_refused_before_running(tmp_path, capsys):
    code, printed, err = run_cli(
        capsys, "bench", "--problems", "easy", "--out", tmp_path / "c",
        "--report", tmp_path / "nowhere" / "README.md",
    )  # fmt: skip
    assert code == 2 and printed == "" and "--report" in err and "does not exist" in err
    assert not (tmp_path / "c").exists()
