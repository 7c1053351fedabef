"""``hpp-irrt locomotion --mode interactive``: the record, the replay, bad input."""

from __future__ import annotations

import json

from hpp_irrt.cli import main


def run_cli(capsys, *argv) -> tuple[int, str, str]:
    code = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_an_interactive_session_writes_its_record_and_replay(capsys, tmp_path):
    record, page = tmp_path / "live.json", tmp_path / "live.html"
    code, out, _ = run_cli(
        capsys,
        *("locomotion", "--problem", "apartment", "--mode", "interactive"),
        *("--device", "simulated", "--seed", "0", "--duration", "6", "-q"),
        *("--json", record, "--html", page),
    )
    assert code == 0, out
    assert "duration:" in out and "m walked" in out and "iteration p50" in out
    data = json.loads(record.read_text())
    assert data["kind"] == "hpp-irrt interactive locomotion session"
    assert data["settings"]["seed"] == 0 and data["settings"]["options"]["period"] == 0.2
    assert data["summary"]["duration"] >= 6.0 and data["summary"]["iterations"] > 25
    assert len(data["root"]["t"]) == len(data["root"]["x"]) == data["summary"]["frames"]
    assert len(data["targets"]["t"]) == len(data["targets"]["goal"]) > 0
    assert {"latency", "cpu", "action", "animate_time"} <= set(data["iterations"][-1])
    html = page.read_text()
    assert "<html" in html.lower() and "interactive session" in html


def test_interactive_mode_refuses_what_it_cannot_do(capsys, tmp_path):
    code, _, err = run_cli(
        capsys, "locomotion", "--problem", "apartment_2d", "--mode", "interactive", "-q"
    )
    assert code == 2 and "planar" in err
    code, _, err = run_cli(
        capsys,
        *("locomotion", "--problem", "apartment", "--mode", "interactive", "-q"),
        *("--record", tmp_path / "r.json"),
    )
    assert code == 2 and "--record" in err
    code, _, err = run_cli(
        capsys, "locomotion", "--problem", "apartment", "--mode", "interactive", "--duration", "0"
    )
    assert code == 2 and "duration" in err
