"""``hpp-irrt interactive`` and ``hpp-irrt replay``: a recorded session replays exactly; a run
record, a cut record or another problem are refused with what is wrong."""

from __future__ import annotations

import json

from hpp_irrt.records import Record, SessionRecord

from .conftest import independent_recheck, run_cli


def test_session_record_replays_to_the_same_tree(session_files, capsys):
    record = SessionRecord.load(session_files["record"])
    assert record.kind == "session" and record.solved and record.event_count > 0
    assert record.path and record.shortcut_time > 0  # the shortcut path, as in the run record
    code, printed, err = run_cli(capsys, "replay", session_files["record"])
    assert (code, err) == (0, "")
    assert "same tree as recorded: True" in printed


def test_run_record_of_a_session_is_a_run_record(session_files):
    data = json.loads(session_files["json"].read_text())
    assert data["kind"] == "run" and data["event_list"] is None and data["device"] is None
    assert data["extra"]["device"] == "simulated" and data["extra"]["samples"] > 0
    assert independent_recheck(data) > 100
    assert (
        Record.read(session_files["json"]).path == SessionRecord.load(session_files["record"]).path
    )


def test_replay_of_a_run_record_says_what_it_is(session_files, capsys):
    code, printed, err = run_cli(capsys, "replay", session_files["json"])
    assert code == 2 and printed == ""
    assert "is a run record" in err and "interactive --record" in err
    assert len(err.strip().splitlines()) == 1


def test_replay_of_a_cut_record_says_it_was_cut(session_files, tmp_path, capsys):
    data = json.loads(session_files["record"].read_text())
    data["event_list"] = data["event_list"][: len(data["event_list"]) // 2]
    cut = tmp_path / "cut.json"
    cut.write_text(json.dumps(data))
    code, _, err = run_cli(capsys, "replay", cut)
    assert code == 2
    assert f"cut session record: it holds {len(data['event_list'])} of the" in err


def test_replay_of_edited_events_is_refused(session_files, tmp_path, capsys):
    data = json.loads(session_files["record"].read_text())
    data["event_list"][0]["activity"] = 0.5 + 0.25 * data["event_list"][0]["activity"]
    edited = tmp_path / "edited.json"
    edited.write_text(json.dumps(data))
    code, _, err = run_cli(capsys, "replay", edited)
    assert code == 2 and "its events were edited" in err


def test_replay_of_an_old_format_is_refused(session_files, tmp_path, capsys):
    old = tmp_path / "v1.json"
    old.write_text(json.dumps({"version": 1, "problem": {"name": "easy"}, "event_list": []}))
    code, _, err = run_cli(capsys, "replay", old)
    assert code == 2 and "format version 1" in err and "record the session again" in err
