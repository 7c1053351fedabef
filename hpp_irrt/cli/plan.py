"""``hpp-irrt plan``: solve a problem with an automatic planner, shorten the path, report."""

from __future__ import annotations

import argparse
import time

from .common import (
    Outputs,
    Progress,
    add_problem_arguments,
    check_output_file,
    load_cli_problem,
    out,
)


def register(sub: argparse._SubParsersAction) -> None:
    from ..planners import PLANNERS

    p = sub.add_parser(
        "plan",
        help="solve a problem with an automatic planner",
        description="Solve a problem with an automatic planner, then shorten the path (random\n"
        "shortcut). Prints the figures; writes the run record and a meshcat replay.",
    )
    add_problem_arguments(p)
    p.add_argument("--planner", choices=sorted(PLANNERS), default="rrtconnect", help="planner")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..run import make_planner, plan

    json_file = check_output_file("--json", args.json)
    html_file = check_output_file("--html", args.html)
    problem = load_cli_problem(args, needs_goal=f"the {args.planner} planner")
    planner = make_planner(args.planner, problem, args.seed)
    with Progress(lambda: planner, args.time_limit, enabled=not args.quiet):
        record, solution, path = plan(problem, planner, args.seed, args.time_limit)
    record.wall_time = time.perf_counter() - args.started
    out(record.summary())
    outputs = Outputs()
    if json_file is not None:
        outputs.write("--json", json_file, record.write)
    if html_file is not None:
        from ..viewer import PlanningViewer, close_server

        try:
            viewer = PlanningViewer(problem)
            for i, tree in enumerate(solution.trees):
                viewer.show_tree(tree, name=f"tree{i}")
            if path is not None:
                viewer.show_path(path)
                viewer.animate(path)
            outputs.write("--html", html_file, viewer.save_html)
        finally:
            close_server()
    return outputs.run_exit_code(record)
