"""Each row says which validation and margin its planner effectively ran; the report prints
them per problem from the rows."""

from __future__ import annotations

import dataclasses

import pytest

from hpp_irrt.bench import fairness
from hpp_irrt.bench.report import _validation_section
from hpp_irrt.problem import load_problem
from hpp_irrt.validation.discretized import certified_margin

from .conftest import make_result


def test_continuous_problem_ours_certified_peers_margin_free_and_not_certified():
    problem = load_problem("easy")
    ours = fairness.effective("ours", problem)
    assert (ours.validation, ours.security_margin, ours.certified) == ("continuous", 0.0, True)
    assert ours.resolution == problem.resolution
    for library in ("ompl", "hpp"):
        peer = fairness.effective(library, problem)
        assert peer.validation == "discretized"
        assert peer.security_margin == 0.0 and not peer.certified
        assert peer.resolution == problem.resolution


def test_discretized_problem_peers_keep_the_certified_margin_on_primitives():
    problem = load_problem("easy", validation="discretized")
    margin = certified_margin(problem.resolution, problem.space.point_speed)
    ours = fairness.effective("ours", problem)
    assert ours.validation == "discretized" and ours.certified
    assert ours.security_margin == pytest.approx(margin)
    for library in ("ompl", "hpp"):  # easy's robot is a box: HPP inflates it
        peer = fairness.effective(library, problem)
        assert peer.security_margin == pytest.approx(margin) and peer.certified


def test_hpp_cannot_inflate_a_mesh_robot_so_its_margin_is_zero():
    problem = load_problem("puzzle_mesh", validation="discretized")
    assert fairness.robot_meshes(problem.robot.urdf)
    assert problem.security_margin > 0
    hpp = fairness.effective("hpp", problem)
    assert hpp.security_margin == 0.0 and not hpp.certified
    assert fairness.effective("ompl", problem).security_margin == problem.security_margin


def test_unknown_library_is_refused_by_name():
    with pytest.raises(ValueError, match="'rospy'"):
        fairness.effective("rospy", load_problem("easy"))


def _row(config, label, seed, checked):
    return dataclasses.replace(make_result(config, label, seed, True), **checked.columns())


def test_report_prints_each_problems_resolution_and_margins_from_the_rows():
    a = fairness.EffectiveValidation("continuous", 0.002, 0.0, True)
    b = fairness.EffectiveValidation("discretized", 0.002, 0.0, False)
    c = fairness.EffectiveValidation("discretized", 1.0, 0.71, True)
    rows = [
        _row("slot", "rrt", 0, a),
        _row("slot", "ompl:RRT", 0, b),
        _row("puzzle_mesh", "rrt", 0, c),
        _row("puzzle_mesh", "ompl:RRT", 0, c),
        make_result("puzzle_mesh", "hpp:BiRRTPlanner", 0, True),  # an old row: no columns
    ]
    text = "\n".join(
        _validation_section(rows, ["slot", "puzzle_mesh"], ["rrt", "ompl:RRT", "hpp:BiRRTPlanner"])
    )
    slot = next(line for line in text.splitlines() if line.startswith("| slot"))
    assert "| 0.002 |" in slot
    assert "continuous, margin 0, certified" in slot
    assert "discretized, margin 0, **not certified**" in slot
    puzzle = next(line for line in text.splitlines() if line.startswith("| puzzle_mesh"))
    assert "| 1 |" in puzzle and "margin 0.71, certified" in puzzle
    assert puzzle.rstrip().endswith("not recorded |")
