"""``hpp-irrt bench``: run a benchmark campaign against OMPL and HPP, export and report it.

::

    hpp-irrt bench --problems hole,silencer --sweep hole_size=0.34,0.30,0.28,0.26 \\
        --planners irrt,rrt,rrtconnect,ompl:RRT,ompl:RRTConnect,hpp:BiRRTPlanner \\
        --users novice,medium,expert --seeds 0:20 --time-limit 20,silencer=60 \\
        --out benchmarks/results/campaign --report benchmarks/README.md \\
        [--scheduler tcp://HOST:8786] [--hpp-python /path/to/hpp-venv/bin/python]

Started again with the same arguments it skips the finished runs and rewrites the table,
exports and report (``--report-only`` runs nothing).
"""

from __future__ import annotations

import argparse
import logging
import shlex
import sys
from pathlib import Path

from .common import EXIT_OK, add_quiet_argument, check_output_file, check_output_folder, out

log = logging.getLogger(__name__)

DEFAULT_PLANNERS = (
    "irrt,rrt,rrtconnect,ompl:RRT,ompl:RRTConnect,hpp:BiRRTPlanner,hpp:DiffusingPlanner"
)


def _sweeps(items: list[str]) -> dict[str, list]:
    from ..bench.spec import BenchError
    from ..scene_generators import parameter_value

    sweeps: dict[str, list] = {}
    for item in items:
        key, sep, values = item.partition("=")
        if not sep or not key or not values:
            raise BenchError(f"--sweep expects NAME=V1,V2,..., got {item!r}")
        sweeps[key] = [parameter_value(v) for v in values.split(",") if v.strip()]
    return sweeps


def build_config(args: argparse.Namespace):
    from ..bench.registry import expand_problems
    from ..bench.spec import (
        CampaignConfig,
        PlannerId,
        ProblemConfig,
        parse_seeds,
        parse_time_limits,
    )

    problems = [ProblemConfig.parse(p) for p in args.problems.split(",") if p.strip()]
    problems = expand_problems(problems, _sweeps(args.sweep))
    default, per_problem = parse_time_limits(args.time_limit)
    return CampaignConfig(
        problems=problems,
        planners=[PlannerId.parse(p) for p in args.planners.split(",") if p.strip()],
        users=[u.strip() for u in args.users.split(",") if u.strip()],
        seeds=parse_seeds(args.seeds),
        time_limit=default if default is not None else 20.0,
        time_limits=per_problem,
        iteration_limit=args.iteration_limit,
        threads=args.threads,
    )


def run(args: argparse.Namespace) -> int:
    from ..bench.campaign import Campaign, CampaignOptions
    from ..bench.execute import ExecutionOptions
    from ..bench.spec import BenchError

    check_output_folder("--out", args.out)
    if args.report:
        check_output_file("--report", args.report)
    config = build_config(args)
    report: Path | str | None = (
        "" if args.no_report else (Path(args.report) if args.report else None)
    )
    options = CampaignOptions(
        out=Path(args.out),
        executor=args.executor,
        scheduler=args.scheduler,
        workers=args.workers,
        execution=ExecutionOptions(hpp_python=args.hpp_python, grace_seconds=args.grace),
        report=report,
        progress=not (args.no_progress or args.quiet),
        command="hpp-irrt bench " + " ".join(shlex.quote(a) for a in sys.argv[2:])
        if sys.argv[1:2] == ["bench"]
        else "hpp-irrt " + " ".join(shlex.quote(a) for a in sys.argv[1:]),
    )
    campaign = Campaign(config, options)
    if args.report_only:
        from ..bench.registry import check_config

        availability = check_config(config, args.hpp_python)
        campaign.check_folder()
        results = campaign.results()
        if not results:
            raise BenchError(f"{args.out} holds no finished run of this campaign")
        from ..bench.results import write_table

        write_table(results, campaign.out)
        path = campaign.finalize(results, availability)
        out(f"{len(results)} runs reported" + (f"; wrote {path}" if path else ""))
        return EXIT_OK
    summary = campaign.run(finalize=not args.no_report)
    out(
        f"{summary.total} runs: {summary.already_done} done before, {summary.executed} run now "
        f"({summary.seconds:.0f} s)"
    )
    for planner, reason in summary.skipped.items():
        out(f"skipped {planner}: {reason}")
    if summary.table:
        out(f"table: {summary.table}")
    if summary.report:
        out(f"report: {summary.report}")
    return EXIT_OK


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "bench",
        help="benchmark campaign: our planners, OMPL and HPP on the same problems",
        description=__doc__,
    )
    p.add_argument("--problems", required=True, help="NAME or NAME:KEY=VALUE, comma separated")
    p.add_argument(
        "--sweep",
        action="append",
        default=[],
        metavar="NAME=V1,V2",
        help="scene-generator parameter values (each problem that takes it)",
    )
    p.add_argument("--planners", default=DEFAULT_PLANNERS, help="comma separated")
    p.add_argument("--users", default="novice,medium,expert", help="simulated users of irrt")
    p.add_argument("--seeds", default="0:20", help="A:B (A..B-1) or a comma list")
    p.add_argument("--time-limit", default="20", help="seconds: S, or S,NAME=S2 per problem")
    p.add_argument("--iteration-limit", type=int, help="also stop each run after N iterations")
    p.add_argument("--threads", type=int, default=1, help="threads per run")
    p.add_argument("--out", required=True, help="campaign folder (results, logs, exports)")
    p.add_argument("--report", help="report file (default OUT/README.md)")
    p.add_argument("--no-report", action="store_true", help="table only: no exports/plots/report")
    p.add_argument("--report-only", action="store_true", help="run nothing; rewrite the outputs")
    p.add_argument("--executor", choices=("dask", "local"), default="dask")
    p.add_argument("--scheduler", help="Dask scheduler address, e.g. tcp://HOST:8786")
    p.add_argument("--workers", type=int, help="concurrent runs (default: number of cores)")
    p.add_argument("--hpp-python", help="interpreter of the HPP venv ($HPP_IRRT_HPP_PYTHON)")
    p.add_argument("--grace", type=float, default=60.0, help="outside time limit slack, s")
    p.add_argument("--no-progress", action="store_true", help="no progress bar (as --quiet)")
    add_quiet_argument(p)
    p.set_defaults(func=run)
