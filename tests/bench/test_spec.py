"""Text forms of campaigns, sweeps, and errors on unknown names."""

from __future__ import annotations

import pytest

from hpp_irrt.bench.registry import check_config, expand_problems
from hpp_irrt.bench.spec import (
    BenchError,
    CampaignConfig,
    PlannerId,
    ProblemConfig,
    parse_seeds,
    parse_time_limits,
)


def test_problem_and_planner_forms():
    p = ProblemConfig.parse("hole:hole_size=0.30")
    assert p.name == "hole" and p.parameter_dict == {"hole_size": 0.3}
    assert ProblemConfig.parse(p.id) == p
    assert PlannerId.parse("ompl:RRTConnect") == PlannerId("ompl", "RRTConnect")
    assert str(PlannerId.parse("rrt")) == "rrt"
    assert parse_seeds("0:3") == [0, 1, 2] and parse_seeds("4,7") == [4, 7]
    assert parse_time_limits("20,silencer=60") == (20.0, {"silencer": 60.0})
    with pytest.raises(BenchError, match="> 0"):
        parse_time_limits("0")


def test_runs_expand_users_for_irrt_only():
    config = CampaignConfig(
        [ProblemConfig("easy")],
        [PlannerId.parse("irrt"), PlannerId.parse("rrt")],
        users=["novice", "expert"],
        seeds=[0, 1],
    )
    labels = sorted({r.label for r in config.runs()})
    assert labels == ["irrt:expert", "irrt:novice", "rrt"]
    assert len(config.runs()) == 6
    assert len({r.key for r in config.runs()}) == 6


def test_sweep_expands_the_problems_that_take_the_parameter():
    problems = expand_problems(
        [ProblemConfig("hole"), ProblemConfig("easy")], {"hole_size": [0.34, 0.3]}
    )
    assert [p.id for p in problems] == ["hole:hole_size=0.34", "hole:hole_size=0.3", "easy"]
    with pytest.raises(BenchError, match="apply to none"):
        expand_problems([ProblemConfig("easy")], {"hole_size": [0.3]})
    with pytest.raises(BenchError, match="no scene generator"):
        expand_problems([ProblemConfig.parse("easy:hole_size=0.3")], {})


def test_unknown_names_list_the_known_ones(no_peers):
    with pytest.raises(BenchError) as err:
        check_config(CampaignConfig([ProblemConfig("nosuch")], [PlannerId.parse("rrt")]))
    assert "nosuch" in str(err.value) and "easy" in str(err.value) and "silencer" in str(err.value)
    with pytest.raises(BenchError) as err:
        check_config(CampaignConfig([ProblemConfig("easy")], [PlannerId.parse("prm")]))
    assert "rrtconnect" in str(err.value) and "ompl:NAME" in str(err.value)
    with pytest.raises(BenchError, match="known"):
        PlannerId.parse("moveit:RRT")
    with pytest.raises(BenchError, match="novice"):
        check_config(
            CampaignConfig([ProblemConfig("easy")], [PlannerId.parse("irrt")], users=["guru"])
        )


def test_unknown_ompl_planner_lists_ompl_planners():
    pytest.importorskip("ompl.geometric")
    with pytest.raises(BenchError) as err:
        check_config(CampaignConfig([ProblemConfig("easy")], [PlannerId.parse("ompl:Nope")]))
    assert "RRTConnect" in str(err.value)
