"""Censored medians, ratios and narrowest clearances of the report."""

from __future__ import annotations

import json

from hpp_irrt.bench import analysis

from .conftest import make_result


def _runs(config, label, times, size=None):
    parameters = json.dumps({"hole_size": size}) if size is not None else "{}"
    return [
        make_result(config, label, i, solved=t is not None, time=t or 0.0, parameters=parameters)
        for i, t in enumerate(times)
    ]


def test_unsolved_runs_count_at_the_limit_and_ratios_are_bounds():
    results = (
        _runs("easy", "irrt:expert", [1.0, 1.0, 2.0])
        + _runs("easy", "rrt", [None, None, 4.0])
        + _runs("easy", "ompl:RRT", [0.5, 0.5, 0.5])
        + _runs("easy", "irrt:novice", [None, None, None])
    )
    table = analysis.cells(results)
    rrt = table[("easy", "rrt")]
    assert rrt.median_time == 5.0 and rrt.censored and rrt.solved == 1
    expert = table[("easy", "irrt:expert")]
    assert str(analysis.speedup(expert, rrt)) == "≥ 5.00×"
    assert str(analysis.speedup(expert, table[("easy", "ompl:RRT")])) == "0.50×"
    novice = table[("easy", "irrt:novice")]
    assert str(analysis.speedup(novice, rrt)) == "both unsolved"
    assert str(analysis.speedup(novice, table[("easy", "ompl:RRT")])).startswith("≤")


def test_narrowest_clearance_solved_in_90_percent():
    results = []
    for size, times in (
        (0.34, [1.0] * 10),
        (0.30, [1.0] * 9 + [None]),
        (0.26, [1.0] * 5 + [None] * 5),
    ):
        results += _runs(f"hole:hole_size={size:g}", "rrt", times, size)
    values = analysis.swept_values(results)["hole"]
    best, points = analysis.narrowest(analysis.cells(results), values, "rrt")
    assert best == 0.30
    assert sorted(points) == [(0.26, 0.5), (0.30, 0.9), (0.34, 1.0)]
    assert analysis.sweep_parameter(results, "hole") == "hole_size"
    assert analysis.configs_in_order(results)[0] == "hole:hole_size=0.34"
