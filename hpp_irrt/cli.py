"""The ``hpp-irrt`` command line: ``plan`` (and the subcommands of other modules).

Results go to standard output (the command's product); diagnostics go through
``logging`` to standard error (``-v`` for more).
"""

from __future__ import annotations

import argparse
import logging
import sys
from collections.abc import Sequence

from .errors import HppIrrtError

log = logging.getLogger("hpp_irrt")


def _out(text: str) -> None:
    sys.stdout.write(text + "\n")
    sys.stdout.flush()


def parse_parameters(items: Sequence[str]) -> dict[str, float | int | str]:
    """``["hole_size=0.3"]`` → ``{"hole_size": 0.3}`` (numbers parsed)."""
    parameters: dict[str, float | int | str] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise argparse.ArgumentTypeError(f"--param expects NAME=VALUE, got {item!r}")
        for cast in (int, float):
            try:
                parameters[key] = cast(value)
                break
            except ValueError:
                continue
        else:
            parameters[key] = value
    return parameters


def positive_float(text: str) -> float:
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


def add_problem_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--problem", required=True, help="shipped problem name or TOML file")
    parser.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="scene generator parameter (e.g. hole_size=0.3)",
    )
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--time-limit", type=positive_float, default=10.0, help="seconds (> 0)")
    parser.add_argument("--json", help="write the run record (figures and path) to this file")
    parser.add_argument("--html", help="write a standalone meshcat replay to this file")


def _cmd_plan(args: argparse.Namespace) -> int:
    from .problem import load_problem
    from .run import plan

    problem = load_problem(args.problem, parse_parameters(args.param))
    run, solution, path = plan(problem, args.planner, args.seed, args.time_limit, None)
    _out(run.summary())
    if args.json:
        run.write(args.json)
        _out(f"wrote {args.json}")
    if args.html:
        from .viewer import PlanningViewer, close_server

        try:
            viewer = PlanningViewer(problem)
            for i, tree in enumerate(solution.trees):
                viewer.show_tree(tree, name=f"tree{i}")
            if path is not None:
                viewer.show_path(path)
                viewer.animate(path)
            viewer.save_html(args.html)
        finally:
            close_server()
        _out(f"wrote {args.html}")
    return 0 if run.solved else 1


def build_parser() -> argparse.ArgumentParser:
    from .planners import PLANNERS

    parser = argparse.ArgumentParser(
        prog="hpp-irrt", description="Interactive motion planning on Pinocchio and Coal"
    )
    parser.add_argument("-v", "--verbose", action="count", default=0)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("plan", help="solve a problem with an automatic planner")
    add_problem_arguments(p)
    p.add_argument("--planner", choices=sorted(PLANNERS), default="rrtconnect")
    p.set_defaults(func=_cmd_plan)
    _register_subcommands(sub)
    return parser


def _register_subcommands(sub: argparse._SubParsersAction) -> None:
    """Subcommands contributed by other modules: sessions, animation, benchmarks."""
    from . import session_cli
    from .bench import cli as bench_cli
    from .locomotion import cli as locomotion_cli

    session_cli.register(sub)
    locomotion_cli.add_animate_parser(sub)
    bench_cli.register(sub)


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(
        level=logging.WARNING - 10 * min(args.verbose, 2),
        format="%(levelname)s %(name)s: %(message)s",
    )
    try:
        return int(args.func(args))
    except HppIrrtError as exc:
        sys.stderr.write(f"error: {exc}\n")
        return 2
    except KeyboardInterrupt:
        _out("interrupted")
        return 130


if __name__ == "__main__":
    sys.exit(main())
