"""Queries with less clearance than the old certified margin load and solve; a start or goal
in collision is told from one closer than the margin, with the option that would load it."""

from __future__ import annotations

import pytest

from hpp_irrt import ConfigurationError, ProblemError, RRTConnect, load_problem
from hpp_irrt.resources import robots_dir
from tests.conftest import assert_path_collision_free

CUBE = robots_dir() / "cube" / "cube.urdf"


def write_problem(tmp_path, name, robot, scale, resolution, start, goal, planner=""):
    """A wall-with-hole problem in units ``scale`` times the metre (the robot a cube of side
    0.2·scale), written as a TOML file."""
    path = tmp_path / f"{name}.toml"
    path.write_text(
        f"""name = "{name}"
[robot]
urdf = "{robot}"
root_joint = "freeflyer"
[scene]
generator = "wall_with_hole"
[scene.parameters]
hole_size = {0.34 * scale}
wall_thickness = {0.1 * scale}
wall_extent = {2.0 * scale}
[bounds]
lower = [{-scale}, {-scale}, {-scale}]
upper = [{scale}, {scale}, {scale}]
[start]
xyz = {start}
[goal]
xyz = {goal}
[planner]
resolution = {resolution}
extend_step = {0.2 * scale}
{planner}
"""
    )
    return path


@pytest.fixture
def goal_3mm(tmp_path):
    """The goal 3.0 mm behind the wall (cube face at x = 0.053, wall face at 0.05), at a
    resolution of 5 mm: the old certified margin was 3.54 mm."""
    return write_problem(
        tmp_path, "goal_3mm", CUBE, 1.0, 0.005, [-0.7, 0.5, 0.5], [0.153, -0.5, -0.5]
    )


@pytest.fixture
def start_3_3_units(tmp_path):
    """A problem 100 times bigger (a cube of 20 units), the start 3.3 units in front of the
    wall, at a resolution of 6.6 units: the old certified margin was 4.67."""
    cube = tmp_path / "cube20.urdf"
    cube.write_text(CUBE.read_text().replace('size="0.2 0.2 0.2"', 'size="20 20 20"'))
    return write_problem(
        tmp_path, "start_3_3", cube, 100.0, 6.6, [-18.3, 50.0, 50.0], [70.0, -50.0, -50.0]
    )


@pytest.mark.parametrize(
    ("fixture", "end", "clearance"),
    [("goal_3mm", "goal", 0.003), ("start_3_3_units", "start", 3.3)],
)
def test_a_query_closer_than_the_old_margin_loads_and_solves(request, fixture, end, clearance):
    problem = load_problem(request.getfixturevalue(fixture))
    assert problem.path_validation.kind == "continuous" and problem.security_margin == 0.0
    q = problem.q_goal if end == "goal" else problem.q_start
    assert problem.checker.clearance(q).distance == pytest.approx(clearance, rel=1e-6)
    old_margin = 0.5 * problem.resolution * problem.space.point_speed
    assert old_margin > clearance  # what made it unloadable
    solution = RRTConnect(problem, seed=0).solve(time_limit=60)
    assert solution.solved
    assert_path_collision_free(problem, solution.path.waypoints)


def test_closer_than_the_certified_margin_says_which_resolution_loads(goal_3mm):
    with pytest.raises(ConfigurationError) as caught:
        load_problem(goal_3mm, validation="discretized")
    message = str(caught.value)
    assert "goal configuration" in message
    assert "collision free but closer to the obstacles than the security margin" in message
    assert "is 3 mm from" in message and "the margin is 3.54 mm" in message
    assert 'validation = "continuous"' in message and "security_margin = 0" in message
    assert "resolution <= 0.0042" in message
    problem = load_problem(goal_3mm, validation="discretized", resolution=0.0042)
    assert problem.path_validation.certified and problem.security_margin < 0.003


def test_closer_than_a_user_margin_says_which_margin_loads(start_3_3_units):
    with pytest.raises(ConfigurationError, match=r"start configuration .* closer to the "):
        load_problem(start_3_3_units, security_margin=4.0)
    with pytest.raises(ConfigurationError) as caught:
        load_problem(start_3_3_units, security_margin=4.0)
    message = str(caught.value)
    assert "is 3.3 m from" in message and "set security_margin below 3.3 m (e.g. 2.9)" in message
    assert "continuous" not in message  # already the validation in use
    assert load_problem(start_3_3_units, security_margin=2.9).security_margin == 2.9
    with pytest.raises(ConfigurationError, match=r'or 0 with validation = "continuous"'):
        load_problem(start_3_3_units, security_margin=4.0, validation="discretized")


def test_in_collision_says_that_no_option_helps(goal_3mm):
    text = goal_3mm.read_text().replace("xyz = [0.153, -0.5, -0.5]", "xyz = [0.1, -0.5, -0.5]")
    goal_3mm.write_text(text)
    with pytest.raises(ConfigurationError) as caught:
        load_problem(goal_3mm)
    message = str(caught.value)
    assert "goal configuration [0.1, -0.5, -0.5, 0.0, 0.0, 0.0, 1.0] is in collision:" in message
    assert "collides with" in message and "wall" in message
    assert "no margin or resolution makes it valid" in message


def test_validation_is_chosen_in_the_problem_file(tmp_path):
    path = write_problem(
        tmp_path,
        "file_choice",
        CUBE,
        1.0,
        0.01,
        [-0.7, 0.5, 0.5],
        [0.7, -0.5, -0.5],
        planner='validation = "discretized"',
    )
    problem = load_problem(path)
    assert problem.path_validation.describe()["kind"] == "discretized"
    assert problem.security_margin == pytest.approx(0.5 * 0.01 * problem.space.point_speed)
    assert load_problem(path, validation="continuous").path_validation.kind == "continuous"
    bad = write_problem(
        tmp_path,
        "bad",
        CUBE,
        1.0,
        0.01,
        [-0.7, 0.5, 0.5],
        [0.7, -0.5, -0.5],
        planner='validation = "exact"',
    )
    with pytest.raises(ProblemError, match=r"unknown validation 'exact'; known: continuous"):
        load_problem(bad)
