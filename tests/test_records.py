"""One record of a run or a session: self-describing, and a replay refuses a problem that
differs from the recorded one in anything that decides the tree, naming the field."""

from __future__ import annotations

import json

import pytest

from hpp_irrt import IterationLimit, load_problem, make_device, replay
from hpp_irrt.records import (
    FORMAT,
    Record,
    RecordError,
    SessionRecord,
    fingerprint_differences,
    local_path_description,
    problem_fingerprint,
    run_record,
)
from hpp_irrt.resources import scenes_dir
from hpp_irrt.run import plan
from hpp_irrt.session import InteractiveSession
from tests.conftest import hole_problem

TETRA_STL = """solid tetra
facet normal 0 0 -1
 outer loop
  vertex 0 0 0
  vertex {s} 0 0
  vertex 0 {s} 0
 endloop
endfacet
facet normal 0 -1 0
 outer loop
  vertex 0 0 0
  vertex 0 0 {s}
  vertex {s} 0 0
 endloop
endfacet
facet normal -1 0 0
 outer loop
  vertex 0 0 0
  vertex 0 {s} 0
  vertex 0 0 {s}
 endloop
endfacet
facet normal 1 1 1
 outer loop
  vertex {s} 0 0
  vertex 0 0 {s}
  vertex 0 {s} 0
 endloop
endfacet
endsolid tetra
"""

ROBOT = """<robot name="tetra"><link name="body">
  <collision><geometry><mesh filename="tetra.stl"/></geometry></collision>
  <visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual>
</link></robot>
"""

PROBLEM = """name = "tetra"
[robot]
urdf = "tetra.urdf"
root_joint = "freeflyer"
[scene]
urdfs = ["{scene}"]
[bounds]
lower = [-1.0, -1.0, -1.0]
upper = [1.0, 1.0, 1.0]
[start]
xyz = [-0.6, -0.6, -0.6]
[goal]
xyz = [0.6, 0.6, 0.6]
"""


def record_session(problem, iterations: int = 64) -> SessionRecord:
    still = make_device("replay", problem, t=[0.0, 600.0], q=[problem.q_start] * 2)
    session = InteractiveSession(problem, still, seed=0)
    return session.run(termination=IterationLimit(iterations)).record


@pytest.fixture
def user_problem(tmp_path):
    """A problem file of the user's: a robot URDF with a mesh, a scene, bounds."""
    (tmp_path / "tetra.stl").write_text(TETRA_STL.format(s=0.2))
    (tmp_path / "tetra.urdf").write_text(ROBOT)
    scene = scenes_dir() / "easy" / "easy.urdf"
    file = tmp_path / "tetra.toml"
    file.write_text(PROBLEM.format(scene=scene.as_posix()))
    return file


def test_overrides_are_recorded_and_reloaded_for_replay(tmp_path):
    problem = load_problem("easy", security_margin=0.002, rotation_weight=0.3)
    record = record_session(problem)
    file = record.save(tmp_path / "session.json")
    loaded = SessionRecord.load(file)
    _, _, same = replay(loaded)  # reloads the problem with the recorded overrides
    assert same
    with pytest.raises(RecordError) as error:
        replay(loaded, load_problem("easy"))
    message = str(error.value)
    assert "recorded on problem 'easy', not this one" in message
    assert "security_margin: recorded 0.002" in message
    assert "rotation_weight: recorded 0.3" in message


def test_a_problem_built_in_code_is_not_replayed_against_the_shipped_one(tmp_path):
    record = record_session(hole_problem(tmp_path, hole_size=0.3))
    with pytest.raises(RecordError) as error:
        replay(record)  # loads the shipped "hole": another scene file, another hole
    message = str(error.value)
    assert "scene file" in message and "built in code: pass it to replay()" in message
    _, _, same = replay(record, hole_problem(tmp_path, hole_size=0.3))
    assert same


def test_content_of_every_urdf_and_mesh_is_fingerprinted(user_problem, tmp_path):
    record = record_session(load_problem(user_problem))
    file = record.save(tmp_path / "session.json")
    assert replay(SessionRecord.load(file))[2]
    names = [name for _, name, _ in record.problem["files"]]
    assert names == ["tetra.urdf", "tetra.stl", "easy.urdf"]
    original = user_problem.read_text()
    edits = [
        (user_problem.parent / "tetra.stl", TETRA_STL.format(s=0.19), "robot file tetra.stl"),
        (user_problem.parent / "tetra.urdf", ROBOT.replace("0.1 0.1", "0.1 0.12"), "tetra.urdf"),
        (user_problem, original.replace("upper = [1.0, 1.0", "upper = [1.0, 0.9"), "upper:"),
    ]
    for path, text, named in edits:
        kept = path.read_text()
        path.write_text(text)
        with pytest.raises(RecordError, match=f"not this one.*{named}"):
            replay(SessionRecord.load(file))
        path.write_text(kept)
    assert replay(SessionRecord.load(file))[2]


def test_the_problem_file_gone_is_said(user_problem, tmp_path):
    file = record_session(load_problem(user_problem)).save(tmp_path / "session.json")
    user_problem.unlink()
    with pytest.raises(RecordError, match="problem file .*tetra.toml no longer exists"):
        replay(SessionRecord.load(file))


def test_fingerprint_differences_name_each_field():
    easy = problem_fingerprint(load_problem("easy"))
    other = problem_fingerprint(
        load_problem("easy", resolution=0.005, extend_step=0.1, validation="discretized")
    )
    assert fingerprint_differences(easy, easy) == []
    assert fingerprint_differences(easy, other) == [
        "extend_step: recorded 0.2, given 0.1",
        "resolution: recorded 0.01, given 0.005",
        f"security_margin: recorded 0.0, given {other['security_margin']!r}",
        "validation: recorded 'continuous', given 'discretized'",
        "verdicts: recorded 'dichotomy', given None",
    ]


@pytest.mark.parametrize(
    ("name", "space"),
    [("easy", "R3 x SO(3)"), ("apartment", "R2 x SO(2)"), ("apartment_2d", "R2")],
)
def test_records_say_how_waypoints_are_joined(name, space):
    description = local_path_description(load_problem(name))
    assert description["space"] == space and "pinocchio.interpolate" in description["not"]


def test_bezier_records_carry_the_control_points():
    problem = load_problem("apartment", steering="bezier", distance="forward")
    description = local_path_description(problem)
    assert description["kind"] == "bezier" and description["max_curvature"] > 0
    fingerprint = problem_fingerprint(problem)
    assert fingerprint["steering"]["kind"] == "bezier"
    assert fingerprint["distance"]["kind"] == "forward"


def test_run_record_round_trip_and_kind(tmp_path):
    problem = load_problem("easy")
    record, _, _ = plan(problem, "rrtconnect", 0, 10.0)
    file = record.write(tmp_path / "run.json")
    data = json.loads(file.read_text())
    assert data["format"] == FORMAT and data["kind"] == "run" and data["version"] == 2
    again = Record.read(file)
    assert again == record and type(again) is Record
    with pytest.raises(RecordError, match="is a run record"):
        SessionRecord.load(file)
    assert run_record(problem, *_planned(problem)).problem == record.problem


def _planned(problem):
    from hpp_irrt import RRTConnect

    planner = RRTConnect(problem, seed=0)
    return planner, planner.solve(time_limit=10.0)


def test_bad_files_are_named(tmp_path):
    for content, match in [
        ("{not json", "truncated or corrupt record"),
        ("[1, 2]", "a JSON object is expected"),
        ('{"path": [[0, 0]]}', "not an hpp-irrt record"),
        (json.dumps({"format": FORMAT, "version": 2, "kind": "run"}), "truncated record: missing"),
        (json.dumps({"format": FORMAT, "version": 3}), "format version 3, this hpp-irrt reads 2"),
    ]:
        file = tmp_path / "bad.json"
        file.write_text(content)
        with pytest.raises(RecordError, match=match):
            Record.read(file)
    with pytest.raises(RecordError, match="is a directory, not a record"):
        Record.read(tmp_path)


def test_a_record_older_than_the_extension_options_replays_as_it_was_grown():
    """Records older than ``partial`` and ``nearest_approximation`` grew their trees with
    every prefix and exact nearest neighbours: replay them so."""
    from hpp_irrt.records import _options_from_dict

    old = _options_from_dict({}, "irrt")
    assert old.partial == "always" and old.nearest_approximation == 0.0
    assert old.nearest_scan == "exact"  # approximate searches before the embedded scan
    new = _options_from_dict({"partial": "adaptive", "nearest_approximation": 0.1}, "birrt")
    assert new.partial == "adaptive" and new.nearest_approximation == 0.1
    assert new.nearest_scan == "exact"
    newest = _options_from_dict({"nearest_scan": "embedded"}, "irrt")
    assert newest.nearest_scan == "embedded"


def test_a_record_older_than_the_dichotomy_verdicts_replays_with_the_gallop():
    """Fingerprints without ``verdicts`` were grown with the prefix search's verdicts: the
    record's problem is rebuilt so, and a problem with the dichotomy is told apart."""
    problem = load_problem("easy")
    recorded = problem_fingerprint(problem)
    assert recorded["verdicts"] == "dichotomy"
    record = record_session(problem)
    record.problem = {k: v for k, v in recorded.items() if k != "verdicts"}
    rebuilt = record.load_problem()
    assert rebuilt.path_validation.options.verdicts == "gallop"
    record.check_problem(rebuilt)  # the same problem as recorded
    with pytest.raises(RecordError, match="verdicts: recorded 'gallop', given 'dichotomy'"):
        record.check_problem(problem)
    discretized = problem_fingerprint(load_problem("easy", validation="discretized"))
    assert discretized["verdicts"] is None
    assert fingerprint_differences({**discretized, "verdicts": None}, discretized) == []


def test_validation_options_are_checked():
    from hpp_irrt.errors import ProblemError

    with pytest.raises(ProblemError, match="verdicts must be"):
        load_problem("easy", validation_options={"verdicts": "bisect"})
    with pytest.raises(ProblemError, match="unexpected keyword argument 'levels'"):
        load_problem("easy", validation_options={"levels": 3})
    with pytest.raises(ProblemError, match="are for the continuous validation"):
        load_problem("easy", validation="discretized", validation_options={"verdicts": "gallop"})
