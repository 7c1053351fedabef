import dataclasses
import json

from hpp_irrt.bench.recheck import COLLIDES
from hpp_irrt.bench.report import _recheck_section
from tests.bench.conftest import make_result


def test_deepest_penetration_in_the_problems_unit_relative_to_its_resolution():
    """Problems come in different units: the deepest penetration is the one deepest relative
    to its problem's resolution, given in that problem's unit (not converted to mm)."""
    metres = dataclasses.replace(
        make_result("hole", "ompl:RRT", 0, True),
        recheck=COLLIDES,
        recheck_depth=0.004,
        resolution=0.01,
    )
    centimetres = dataclasses.replace(
        make_result("hole_x100", "ompl:RRT", 1, True),
        recheck=COLLIDES,
        recheck_depth=0.2,
        resolution=1.0,
    )
    results = [metres, centimetres]
    text = "\n".join(_recheck_section(results, {}, ["hole", "hole_x100"], ["ompl:RRT"]))
    row = next(line for line in text.splitlines() if line.startswith("| ompl:RRT"))
    assert "0.004 (hole, 0.4× resolution)" in row
    assert "hole, hole_x100" in row
    assert "mm" not in text


def test_device_loop_table_gives_the_loops_cpu_share_and_marks_runs_without_it():
    """The device-loop table: rate, p99 period and the loop's CPU share per user level; runs
    of a version that did not record the share show `-` rather than 0."""
    from hpp_irrt.bench.report import _device_section

    def irrt(seed, extra):
        return dataclasses.replace(
            make_result("hole", "irrt:medium", seed, True), extra=json.dumps(extra)
        )

    new = {"loop_rate_hz": 990.0, "period_p99_ms": 1.2}
    results = [
        irrt(0, {**new, "loop_cpu_share": 0.2}),
        irrt(1, {**new, "loop_cpu_share": 0.3}),
        dataclasses.replace(
            make_result("hole", "irrt:expert", 0, True),
            extra=json.dumps({"loop_rate_hz": 850.0, "period_p99_ms": 4.5}),
        ),
    ]
    lines = _device_section(results, ["irrt:medium", "irrt:expert"], "2 concurrent runs")
    assert "median CPU (cores)" in next(line for line in lines if line.startswith("| IRRT user"))
    medium = next(line for line in lines if line.startswith("| irrt:medium"))
    expert = next(line for line in lines if line.startswith("| irrt:expert"))
    assert medium.split("|")[1:-1][-1].strip() == "0.25"  # median of 0.2 and 0.3
    assert expert.split("|")[1:-1][-1].strip() == "-"


def test_the_report_says_how_many_runs_shared_the_machine_as_the_sessions_ran_them():
    """The setup and the device-loop text follow the sessions' executors (a campaign run one
    at a time must not say that two runs shared the cores)."""
    from hpp_irrt.bench.report import _concurrency

    assert _concurrency([{"workers": 1}]) == "one run at a time"
    assert _concurrency([{"workers": 2}, {"workers": 2}]) == "2 concurrent runs"
    assert _concurrency([{"workers": 2}, {"workers": 1}]) == "1 or 2 concurrent runs"
    assert _concurrency([{}]) == "an unrecorded number of concurrent runs"


def test_the_reports_command_resumes_the_campaign_in_the_folder_it_describes():
    """A campaign run in a scratch folder and copied elsewhere: the report's command names
    the folder of the report (what resumes it), every other argument as recorded."""
    from pathlib import Path

    from hpp_irrt.bench.report import _resume_command

    ran = "hpp-irrt bench --problems hole:hole_size=0.3 --seeds 0:10 --out /tmp/camp/x -q"
    assert _resume_command(ran, Path("benchmarks/results/x")) == (
        "hpp-irrt bench --problems hole:hole_size=0.3 --seeds 0:10 --out benchmarks/results/x -q"
    )
    assert _resume_command("hpp-irrt bench --out=/tmp/a", Path("b c")) == (
        "hpp-irrt bench '--out=b c'"
    )
    assert _resume_command("", Path("x")) == "hpp-irrt bench ..."


def test_headline_gives_the_best_guided_planner_and_the_medium_user_against_the_fastest_peer():
    """The issue's targets are for the medium user: the headline gives it beside the best
    guided planner and user, with both ratios to the fastest peer."""
    from hpp_irrt.bench.analysis import cells
    from hpp_irrt.bench.report import _headline

    def runs(label, times):
        return [make_result("hard", label, s, True, t) for s, t in enumerate(times)]

    results = (
        runs("irrt:expert", [0.5, 0.5, 0.5])
        + runs("irrt:medium", [3.0, 3.0, 3.0])
        + runs("birrt:medium", [1.5, 1.5, 1.5])
        + runs("ompl:RRT", [4.5, 4.5, 4.5])  # under the rows' 5 s limit
    )
    irrt = ["irrt:expert", "irrt:medium", "birrt:medium"]
    lines = _headline(cells(results), ["hard"], irrt, ["ompl:RRT"])
    assert "guided, medium user" in lines[4] and "ratio, medium" in lines[4]
    row = [x.strip() for x in next(x for x in lines if x.startswith("| hard")).split("|")[1:-1]]
    assert row[1].startswith("irrt:expert 0.5") and row[2].startswith("birrt:medium 1.5")
    assert row[3].startswith("ompl:RRT 4.5") and row[4] == "9.00×" and row[5] == "3.00×"
