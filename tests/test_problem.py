import logging

import numpy as np
import pytest

from hpp_irrt import ConfigurationError, ModelError, ProblemError, load_problem, shipped_problems
from hpp_irrt.resources import robots_dir

CUBE = (robots_dir() / "cube" / "cube.urdf").as_posix()


def write(tmp_path, body: str):
    path = tmp_path / "p.toml"
    path.write_text(body)
    return path


BASE = f"""
name = "t"
[robot]
urdf = "{CUBE}"
root_joint = "freeflyer"
[scene]
generator = "wall_with_hole"
[bounds]
lower = [-1, -1, -1]
upper = [1, 1, 1]
[start]
xyz = [-0.7, 0.5, 0.5]
[goal]
xyz = [0.7, -0.5, -0.5]
"""


def test_shipped_problems_load():
    names = shipped_problems()
    assert {"easy", "hole", "silencer", "apartment", "apartment_2d"} <= set(names)
    for name in names:
        problem = load_problem(name)
        assert problem.q_goal is not None and not problem.checker.in_collision(problem.q_start)
        assert problem.guide is not None and problem.guide.shape[1] == problem.space.nq


def test_root_joints_of_shipped_problems():
    assert load_problem("silencer").space.nq == 7
    assert load_problem("apartment").space.nq == 4
    assert load_problem("apartment_2d").space.nq == 2


def test_hole_size_is_overridable():
    wide, narrow = load_problem("hole"), load_problem("hole", {"hole_size": 0.25})
    q = np.array([0.0, 0.05, 0.0, 0, 0, 0, 1])  # cube 5 cm off the hole centre
    assert not wide.checker.in_collision(q)
    assert narrow.checker.in_collision(q)
    assert narrow.parameters["hole_size"] == 0.25


def test_unknown_problem_lists_known_ones():
    with pytest.raises(ProblemError, match=r"unknown problem 'nope'.*easy.*hole"):
        load_problem("nope")


def test_user_file_loads(tmp_path):
    problem = load_problem(write(tmp_path, BASE))
    assert problem.name == "t" and problem.parameters == {}


@pytest.mark.parametrize(
    ("edit", "error", "match"),
    [
        (
            lambda s: s.replace('root_joint = "freeflyer"\n', ""),
            ProblemError,
            "missing key 'root_joint' in \\[robot\\]",
        ),
        (
            lambda s: s.replace("[goal]\nxyz = [0.7, -0.5, -0.5]", "[goal]\nxyz = [0.7, -0.5]"),
            ProblemError,
            "xyz and rpy need 3 values",
        ),
        (
            lambda s: s.replace("lower = [-1, -1, -1]", "lower = [-1, -1]"),
            ProblemError,
            "bounds.lower must have 3 values",
        ),
        (
            lambda s: s.replace("lower = [-1, -1, -1]", "lower = [-1, 2, -1]"),
            ProblemError,
            "inverted or empty bounds on axis y",
        ),
        (
            lambda s: s.replace("xyz = [-0.7, 0.5, 0.5]", "xyz = [0.0, 0.5, 0.5]"),
            ConfigurationError,
            "start configuration .* is in collision: cube_0 collides with",
        ),
        (
            lambda s: s.replace("xyz = [0.7, -0.5, -0.5]", "xyz = [1.7, -0.5, -0.5]"),
            ConfigurationError,
            "goal: coordinate 0 = 1.7 is out of bounds",
        ),
        (
            lambda s: s.replace("xyz = [0.7, -0.5, -0.5]", "q = [0.7, -0.5, -0.5, 0, 0, 0.5, 0.5]"),
            ConfigurationError,
            "quaternion .* has norm 0.707107, not 1",
        ),
        (
            lambda s: s.replace('root_joint = "freeflyer"', 'root_joint = "ball"'),
            ProblemError,
            "root_joint 'ball' unknown",
        ),
        (
            lambda s: s.replace('generator = "wall_with_hole"', 'generator = "castle"'),
            ProblemError,
            "castle",
        ),
        (
            lambda s: s.replace("cube.urdf", "nothere.urdf"),
            ModelError,
            "nothere.urdf: no such URDF file",
        ),
        (lambda s: s + "\n[[", ProblemError, "not valid TOML"),
    ],
)
def test_bad_problem_files(tmp_path, edit, error, match):
    with pytest.raises(error, match=match):
        load_problem(write(tmp_path, edit(BASE)))


def test_near_unit_quaternion_is_normalised(tmp_path):
    text = BASE.replace("xyz = [0.7, -0.5, -0.5]", "q = [0.7, -0.5, -0.5, 0, 0, 0.7071, 0.7071]")
    q = load_problem(write(tmp_path, text)).q_goal
    assert np.linalg.norm(q[3:]) == pytest.approx(1.0, abs=1e-15)


def test_guide_leaving_the_bounds_is_refused(tmp_path):
    text = BASE + "[guide]\nwaypoints = [{xyz = [-0.7, 0.5, 0.5]}, {xyz = [0.0, 0.0, 1.5]}]\n"
    with pytest.raises(
        ConfigurationError, match="guide waypoint 1: coordinate 2 = 1.5 is out of bounds"
    ):
        load_problem(write(tmp_path, text))


def test_scene_parameters_without_generator(tmp_path):
    text = BASE.replace('generator = "wall_with_hole"', "urdfs = []")
    with pytest.raises(ProblemError, match="takes no parameters"):
        load_problem(write(tmp_path, text), {"hole_size": 0.3})


def test_a_directory_is_not_a_problem_file(tmp_path):
    (tmp_path / "a.toml").write_text(BASE)
    with pytest.raises(ProblemError, match=r"is a directory, not a problem file \(problem files "
                       r"in it: a\.toml\)"):  # fmt: skip
        load_problem(tmp_path)
    (tmp_path / "empty").mkdir()
    with pytest.raises(ProblemError, match=r"is a directory.*no \.toml file in it"):
        load_problem(tmp_path / "empty")


def test_a_shipped_name_is_found_beside_a_folder_of_that_name(tmp_path, monkeypatch):
    (tmp_path / "easy").mkdir()
    monkeypatch.chdir(tmp_path)
    assert load_problem("easy").name == "easy"
    with pytest.raises(ProblemError, match="is a directory"):
        load_problem("./easy")


@pytest.mark.parametrize(
    ("hole_size", "validation", "said"),
    [
        (0.15, "continuous", True),
        (0.21, "continuous", False),  # no margin: 1 cm of play is a passage
        (0.21, "discretized", True),  # its certified margin of 7.1 mm on each side closes it
        (0.25, "discretized", False),
    ],
)
def test_a_passage_narrower_than_the_robot_is_said(caplog, hole_size, validation, said):
    caplog.set_level(logging.WARNING, logger="hpp_irrt.problem")
    load_problem("hole", {"hole_size": hole_size}, validation=validation)
    message = f"hole_size = {hole_size:g} m) is narrower than the robot (0.2 m at its narrowest"
    assert (message in caplog.text) is said
