"""``hpp-irrt interactive``: IRRT guided by a device or a simulated user, recorded for replay."""

from __future__ import annotations

import argparse
import logging
import time

from .common import (
    CliError,
    Outputs,
    Progress,
    add_problem_arguments,
    check_output_file,
    load_cli_problem,
    out,
)

log = logging.getLogger(__name__)


def register(sub: argparse._SubParsersAction) -> None:
    from ..devices import DEVICE_KINDS, DEXTERITIES

    p = sub.add_parser(
        "interactive",
        help="plan with IRRT guided by a device or a simulated user",
        description="Plan with the Interactive-RRT guided by a device (or a simulated user),\n"
        "shorten the path, report; --record saves the session for an exact replay.",
    )
    add_problem_arguments(p)
    p.add_argument(
        "--planner",
        choices=("irrt", "birrt"),
        default="irrt",
        help="irrt: the paper's Interactive-RRT (one tree from the start); birrt: the "
        "bidirectional IRRT (RRT-Connect, the user guiding the tree nearer to them)",
    )
    p.add_argument("--device", choices=DEVICE_KINDS, default="simulated", help="device")
    p.add_argument(
        "--dexterity", choices=tuple(DEXTERITIES), default="medium", help="simulated user's level"
    )
    p.add_argument(
        "--record", help="save the session (device samples, events, seed, options) for replay"
    )
    p.add_argument("--replay-device", help="with --device replay: the .npz device log to play")
    p.add_argument("--live", action="store_true", help="print the meshcat URL and update it live")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..devices import make_device
    from ..planners import Extension
    from ..session import InteractiveSession

    if args.device == "replay" and not args.replay_device:
        raise CliError("--device replay needs --replay-device FILE (an .npz device log)")
    json_file = check_output_file("--json", args.json)
    html_file = check_output_file("--html", args.html)
    record_file = check_output_file("--record", args.record)
    problem = load_cli_problem(args)
    options = {"file": args.replay_device} if args.device == "replay" else {}
    device = make_device(args.device, problem, args.dexterity, args.seed, **options)
    if device.in_process:
        log.warning(
            "the %s device takes its input from a Jupyter widget: from the command line it "
            "never moves, and IRRT runs as plain RRT (use it in a notebook)",
            args.device,
        )
    viewer = None
    if html_file is not None or args.live:
        from ..viewer import PlanningViewer

        viewer = PlanningViewer(problem)
        if args.live:
            out(f"meshcat: {viewer.url()}")
    try:
        from ..devices import problem_dexterity
        from ..planners import INTERACTIVE_PLANNERS
        from ..session import interaction_options

        options = interaction_options(
            problem,
            problem_dexterity(problem, args.dexterity),
            INTERACTIVE_PLANNERS[args.planner].Options,
        )
        session = InteractiveSession(problem, device, options, seed=args.seed, viewer=viewer)
        with Progress(lambda: session.planner, args.time_limit, enabled=not args.quiet):
            result = session.run(time_limit=args.time_limit)
        stats = result.device_stats
        record = result.record.with_shortcut(result.path, result.shortcut_time)
        record.wall_time = time.perf_counter() - args.started
        record.extra = {
            "device": args.device,
            "dexterity": args.dexterity,
            **stats,
            "outcomes": {
                e.name.lower(): int(n)
                for e, n in zip(Extension, result.planner.outcomes, strict=True)
            },
        }
        out(record.summary())
        out(
            f"device {args.device} ({args.dexterity})  samples {stats['samples']}  "
            f"rejected {stats['rejected']}  loop rate {stats['loop_rate_hz']:.0f} Hz  "
            f"p99 period {stats['period_p99_ms']:.2f} ms  "
            f"loop CPU {stats['loop_cpu_share']:.2f} core"
            + ("  DISCONNECTED" if stats["disconnected"] else "")
        )
        outputs = Outputs()
        if json_file is not None:
            outputs.write("--json", json_file, record.as_run().write)
        if record_file is not None:
            outputs.write("--record", record_file, record.write)
        if html_file is not None:
            outputs.write("--html", html_file, viewer.save_html)
    finally:
        if viewer is not None:
            from ..viewer import close_server

            close_server()
    return outputs.run_exit_code(record)
