"""``hpp-irrt interactive`` (IRRT with a device or a simulated user) and ``hpp-irrt replay``."""

from __future__ import annotations

import argparse
import logging

from .cli import _out, add_problem_arguments, parse_parameters

log = logging.getLogger(__name__)


def _cmd_interactive(args: argparse.Namespace) -> int:
    from .devices import DEVICE_KINDS, make_device
    from .problem import load_problem
    from .run import record
    from .session import InteractiveSession

    if args.device not in DEVICE_KINDS:
        raise SystemExit(f"unknown device {args.device!r}; known: {', '.join(DEVICE_KINDS)}")
    problem = load_problem(args.problem, parse_parameters(args.param))
    options = {"file": args.replay_device} if args.device == "replay" else {}
    device = make_device(args.device, problem, args.dexterity, args.seed, **options)
    if device.in_process:
        log.warning(
            "the %s device takes its input from a Jupyter widget: from the command line it "
            "never moves, and IRRT runs as plain RRT (use it in a notebook)",
            args.device,
        )
    viewer = None
    if args.html or args.live:
        from .viewer import PlanningViewer

        viewer = PlanningViewer(problem)
        if args.live:
            _out(f"meshcat: {viewer.url()}")
    try:
        session = InteractiveSession(problem, device, seed=args.seed, viewer=viewer)
        result = session.run(time_limit=args.time_limit)
        extra = {"device": args.device, "dexterity": args.dexterity, **result.device_stats}
        extra["outcomes"] = dict(
            zip(
                ("collision", "obstacle", "advanced", "reached"),
                result.planner.outcomes.tolist(),
                strict=True,
            )
        )
        run = record(
            problem, result.planner, result.solution, result.path, result.shortcut_time, extra
        )
        _out(run.summary())
        stats = result.device_stats
        _out(
            f"device {args.device} ({args.dexterity})  samples {stats['samples']}  "
            f"rejected {stats['rejected']}  "
            f"loop rate {stats['loop_rate_hz']:.0f} Hz  p99 period {stats['period_p99_ms']:.2f} ms"
            + ("  DISCONNECTED" if stats["disconnected"] else "")
        )
        if args.json:
            run.write(args.json)
            _out(f"wrote {args.json}")
        if args.record:
            result.record.save(args.record)
            _out(f"wrote {args.record}")
        if args.html:
            viewer.save_html(args.html)
            _out(f"wrote {args.html}")
    finally:
        if viewer is not None:
            from .viewer import close_server

            close_server()
    return 0 if run.solved else 1


def _cmd_replay(args: argparse.Namespace) -> int:
    from .session import replay
    from .session_record import SessionRecord

    record = SessionRecord.load(args.file)
    solution, planner, same = replay(record)
    st = solution.stats
    _out(
        f"replayed {record.steps} steps of {record.planner} (seed {record.seed}) "
        f"on {record.problem['name']}: "
        f"solved {solution.solved}  nodes {st.nodes}  collision checks {st.collision_checks}"
    )
    _out(f"same tree as recorded: {same}")
    return 0 if same else 1


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("interactive", help="plan with IRRT guided by a device or a simulated user")
    add_problem_arguments(p)
    p.add_argument(
        "--device",
        default="simulated",
        help="simulated, keyboard, gamepad, spacemouse, replay, haptic",
    )
    p.add_argument("--dexterity", default="medium", help="simulated user: novice, medium or expert")
    p.add_argument(
        "--record", help="save the session (device samples, events, seed, options) for replay"
    )
    p.add_argument("--replay-device", help="with --device replay: the .npz device log to play")
    p.add_argument("--live", action="store_true", help="print the meshcat URL and update it live")
    p.set_defaults(func=_cmd_interactive)
    p = sub.add_parser("replay", help="replay a recorded session and check it gives the same tree")
    p.add_argument("file")
    p.set_defaults(func=_cmd_replay)
