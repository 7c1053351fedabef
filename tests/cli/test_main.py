"""Bad input to ``hpp-irrt`` gives a specific one- or two-line message and the exit code of
its kind, never a traceback; ``--help`` shows defaults and the exit codes."""

from __future__ import annotations

import logging
import os
import subprocess
import sys
from pathlib import Path

import pytest

from hpp_irrt.resources import problems_dir, robots_dir

from .conftest import run_cli

HOLE = (problems_dir() / "hole.toml").read_text()
ROBOT_WITH_MESH = (
    '<robot name="m"><link name="body"><collision><geometry><mesh filename="{mesh}"/>'
    "</geometry></collision></link></robot>"
)


def problem_file(folder: Path, name: str, text: str) -> Path:
    """``text`` (a problem file) with the shipped robots' paths made absolute."""
    file = folder / f"{name}.toml"
    file.write_text(text.replace("../../robots", robots_dir().as_posix()))
    return file


@pytest.fixture(scope="module")
def inputs(tmp_path_factory) -> dict[str, Path]:
    """Files for the bad inputs."""
    folder = tmp_path_factory.mktemp("inputs")
    goal = HOLE.index("[goal]")
    files = {"folder": folder, "no_goal": problem_file(folder, "no_goal", HOLE[:goal] + "\n")}
    for name, mesh, content in [("xyz", "part.xyz", "1 2 3\n"), ("empty", "empty.stl", "")]:
        (folder / mesh).write_text(content)
        urdf = folder / f"{name}.urdf"
        urdf.write_text(ROBOT_WITH_MESH.format(mesh=mesh))
        files[f"mesh_{name}"] = problem_file(
            folder, f"mesh_{name}", HOLE.replace("../../robots/cube/cube.urdf", urdf.as_posix())
        )
    files["a_file"] = folder / "file.txt"
    files["a_file"].write_text("not a folder")
    files["bad_toml"] = problem_file(folder, "bad_toml", "name = [\n")
    return files


#: (id, arguments — ``{name}`` is a file of the ``inputs`` fixture —, exit code, message)
BAD_INPUTS = [
    ("no command", [], 2, "the following arguments are required: COMMAND"),
    ("unknown command", ["solve"], 2, "invalid choice: 'solve'"),
    ("unknown problem", ["plan", "--problem", "nope"], 2, "unknown problem 'nope'"),
    ("problem is a folder", ["plan", "--problem", "{folder}"], 2, "is a directory, not a problem"),
    ("bad TOML", ["plan", "--problem", "{bad_toml}"], 2, "not valid TOML"),
    (
        "no [goal] for plan",
        ["plan", "--problem", "{no_goal}"],
        2,
        "the problem has no [goal], and the rrtconnect planner needs one",
    ),
    ("negative seed", ["plan", "--problem", "easy", "--seed", "-1"], 2, "must be an integer >= 0"),
    ("seed 1.5", ["plan", "--problem", "easy", "--seed", "1.5"], 2, "must be an integer >= 0"),
    ("time limit 0", ["plan", "--problem", "easy", "--time-limit", "0"], 2, "must be a finite"),
    ("time limit nan", ["plan", "--problem", "easy", "--time-limit", "nan"], 2, "must be a finite"),
    (
        "--param without =",
        ["plan", "--problem", "hole", "--param", "hole_size"],
        2,
        "argument --param: expects NAME=VALUE (e.g. hole_size=0.3), got 'hole_size'",
    ),
    (
        "--param unknown",
        ["plan", "--problem", "hole", "--param", "hole=0.3"],
        2,
        "has no parameter 'hole'",
    ),
    (
        "--param out of range",
        ["plan", "--problem", "hole", "--param", "hole_size=-1"],
        2,
        "hole_size",
    ),
    (
        "--param on a problem without generator",
        ["plan", "--problem", "easy", "--param", "hole_size=0.3"],
        2,
        "has no [scene] generator",
    ),
    ("unknown planner", ["plan", "--problem", "easy", "--planner", "prm"], 2, "invalid choice"),
    (
        "unsupported mesh format",
        ["plan", "--problem", "{mesh_xyz}"],
        2,
        "unsupported mesh format '.xyz'; supported formats: STL, OBJ, DAE",
    ),
    (
        "unreadable mesh",
        ["plan", "--problem", "{mesh_empty}"],
        2,
        "empty.stl is not a readable STL file",
    ),
    (
        "--json in a missing folder",
        ["plan", "--problem", "easy", "--json", "{folder}/missing/run.json"],
        2,
        "missing does not exist",
    ),
    (
        "--html under a file",
        ["plan", "--problem", "easy", "--html", "{a_file}/run.html"],
        2,
        "file.txt is not a directory",
    ),
    ("--json a folder", ["plan", "--problem", "easy", "--json", "{folder}"], 2, "is a directory"),
    (
        "--record a folder",
        ["interactive", "--problem", "easy", "--record", "{folder}"],
        2,
        "--record {folder}: is a directory; give a file name",
    ),
    ("unknown device", ["interactive", "--problem", "easy", "--device", "mouse"], 2, "choose from"),
    (
        "unknown dexterity",
        ["interactive", "--problem", "easy", "--dexterity", "pro"],
        2,
        "invalid choice: 'pro'",
    ),
    (
        "replay device without log",
        ["interactive", "--problem", "easy", "--device", "replay"],
        2,
        "--device replay needs --replay-device FILE",
    ),
    ("replay a missing file", ["replay", "{folder}/none.json"], 2, "no such session record"),
    ("replay a corrupt file", ["replay", "{bad_toml}"], 2, "truncated or corrupt record"),
    (
        "animate a missing record",
        ["animate", "--path", "{folder}/none.json", "--html", "{folder}/w.html"],
        2,
        "no such record",
    ),
    (
        "bench --out a file",
        ["bench", "--problems", "easy", "--planners", "rrt", "--out", "{a_file}"],
        2,
        "--out {a_file}: is a file, not a folder",
    ),
    (
        "bench negative seeds",
        ["bench", "--problems", "easy", "--seeds", "1,-3", "--out", "{folder}/c"],
        2,
        "seeds must be integers >= 0",
    ),
]


@pytest.mark.parametrize(
    ("argv", "code", "message"), [c[1:] for c in BAD_INPUTS], ids=[c[0] for c in BAD_INPUTS]
)
def test_bad_input_is_one_clear_message(inputs, capsys, argv, code, message):
    argv = [a.format(**inputs) for a in argv]
    got, printed, err = run_cli(capsys, *argv)
    assert got == code
    assert message.format(**inputs) in err
    assert "Traceback" not in err and printed == ""
    assert 1 <= len(err.strip().splitlines()) <= 2, err


def test_a_passage_narrower_than_the_robot_is_said(capsys, caplog):
    caplog.set_level(logging.WARNING)
    code, printed, _ = run_cli(
        capsys, "plan", "--problem", "hole", "--param", "hole_size=0.15", "--time-limit", "0.5"
    )
    assert code == 1 and "solved False" in printed
    assert "hole_size = 0.15 m) is narrower than the robot (0.2 m at its narrowest" in caplog.text


def test_console_script_prints_no_traceback(inputs, tmp_path):
    """The installed ``hpp-irrt`` end to end: messages on stderr, codes as documented."""
    script = Path(sys.executable).with_name("hpp-irrt")
    env = {**os.environ, "COLUMNS": "100"}
    for argv, code, message in [
        (["plan", "--problem", "easy", "--seed", "-1"], 2, "must be an integer >= 0"),
        (["plan", "--problem", str(inputs["no_goal"])], 2, "has no [goal]"),
        (["plan", "--problem", "hole", "--param", "hole_size=0.15", "--time-limit", "0.3"], 1,
         "narrower than the robot"),
    ]:  # fmt: skip
        result = subprocess.run(
            [str(script), *argv], capture_output=True, text=True, env=env, timeout=120
        )
        assert result.returncode == code, result.stderr
        assert message in result.stderr and "Traceback" not in result.stderr
        assert len(result.stderr.strip().splitlines()) <= 2, result.stderr


def test_help_shows_defaults_choices_and_exit_codes(capsys):
    code, printed, _ = run_cli(capsys, "interactive", "--help")
    assert code == 0
    flat = " ".join(printed.split())
    assert "--seed SEED seed of the planner (>= 0) (default: 0)" in flat
    assert "{simulated,keyboard,gamepad,spacemouse,replay,haptic}" in flat
    assert "(default: simulated)" in flat and "{novice,medium,expert}" in flat
    assert "(default: 10.0)" in flat and "130 interrupted" in flat
