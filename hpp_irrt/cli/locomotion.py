"""``hpp-irrt locomotion``: a walking character guided by a device (paper §4).

``--mode semi`` (Algorithm 2, known goal): IRRT on the character's bounding box (x, y, θ)
with Bézier local paths and the forward-favouring walking distance, guided by the device;
shortcut; TOPPRA root trajectory under the gait library's limits; whole-body walking
animation of the ``human`` model. The JSON record is the session's (figures, the Bézier
root path with its control points, every setting) plus the walk's figures; the HTML shows
the scene and the character walking (play and scrub).

``--mode interactive`` (Algorithm 3, no goal): the user moves a target and the character
follows it for ``--duration`` seconds (a simulated user moving the target room to room on
a virtual clock; a hardware device on the wall clock), planning, timing and animating one
short segment per iteration. The JSON is the session's record (settings, targets, played
root, per-iteration timings, events); the HTML replays the whole session with the targets.
Ctrl-C ends the session and writes what was played.
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
import time

import numpy as np

from .common import (
    Outputs,
    Progress,
    add_problem_arguments,
    check_output_file,
    out,
    positive_float,
)

log = logging.getLogger(__name__)

MODES = ("semi", "interactive")


def register(sub: argparse._SubParsersAction) -> None:
    from ..devices import DEVICE_KINDS, DEXTERITIES

    p = sub.add_parser(
        "locomotion",
        help="a walking character guided by a device (semi-interactive or interactive planner)",
        description=__doc__.split("\n\n")[1],
    )
    add_problem_arguments(p)
    p.set_defaults(time_limit=120.0)
    p.add_argument("--mode", choices=MODES, default="semi", help="which locomotion planner")
    p.add_argument("--device", choices=DEVICE_KINDS, default="simulated", help="device")
    p.add_argument(
        "--dexterity", choices=tuple(DEXTERITIES), default="medium", help="simulated user's level"
    )
    p.add_argument("--record", help="save the session (events, seed, options) for replay")
    p.add_argument(
        "--duration",
        type=positive_float,
        default=60.0,
        help="interactive mode: session time, s (> 0)",
    )
    p.add_argument(
        "--realtime",
        action="store_true",
        help="interactive mode: pace the session on the wall clock (hardware devices do)",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.mode == "interactive":
        return run_interactive(args)
    return run_semi(args)


def run_interactive(args: argparse.Namespace) -> int:
    """Algorithm 3 for ``--duration`` s; the record and the HTML of what was played."""
    from dataclasses import replace

    from ..locomotion.interactive import InteractiveLocomotion, InteractiveOptions
    from ..locomotion.semi_interactive import walking_problem
    from .common import EXIT_INTERRUPTED, EXIT_OK, CliError, parse_parameters

    json_file = check_output_file("--json", args.json)
    html_file = check_output_file("--html", args.html)
    if args.record is not None:
        raise CliError(
            "--record is for --mode semi; the interactive session's --json is its record"
        )
    problem = walking_problem(args.problem, parameters=parse_parameters(args.param))
    realtime = args.realtime or args.device in ("gamepad", "spacemouse", "haptic")
    options = replace(InteractiveOptions(), realtime=realtime)
    session = InteractiveLocomotion(
        problem, args.device, seed=args.seed, options=options, dexterity=args.dexterity
    )
    result = session.run(args.duration)
    lat = session.latencies() * 1e3
    out(
        f"{result.termination}: {result.duration:.1f} s played, {result.iterations} iterations, "
        f"{result.distance:.1f} m walked, iteration p50 {np.percentile(lat, 50):.1f} ms "
        f"p95 {np.percentile(lat, 95):.1f} ms max {lat.max():.1f} ms, {len(result.events)} events"
    )
    for event in result.events:
        if event.kind in ("disconnected", "silent", "unreachable"):
            out(f"  t = {event.t:.1f} s: {event.kind}: {event.message}")
    outputs = Outputs()
    if json_file is not None:
        outputs.write("--json", json_file, session.save_json)
    if html_file is not None:
        outputs.write("--html", html_file, session.save_html)
    if result.termination == "KeyboardInterrupt":
        return EXIT_INTERRUPTED
    return outputs.exit_code(EXIT_OK)


def run_semi(args: argparse.Namespace) -> int:
    from ..devices import make_device
    from ..locomotion.metrics import walk_quality
    from ..locomotion.semi_interactive import SemiInteractivePlanner, walking_problem
    from .common import parse_parameters

    json_file = check_output_file("--json", args.json)
    html_file = check_output_file("--html", args.html)
    record_file = check_output_file("--record", args.record)
    problem = walking_problem(args.problem, parameters=parse_parameters(args.param))
    device = make_device(args.device, problem, args.dexterity, args.seed)
    planner = SemiInteractivePlanner(problem, device, seed=args.seed)
    with Progress(lambda: planner.session.planner, args.time_limit, enabled=not args.quiet):
        result = planner.run(args.time_limit)
    session = result.session
    record = session.record.with_shortcut(result.path, session.shortcut_time)
    record.wall_time = time.perf_counter() - args.started
    walk = {}
    if result.solved:
        walk = dataclasses.asdict(walk_quality(result.trajectory))
    record.extra = {
        "mode": args.mode,
        "device": args.device,
        "dexterity": args.dexterity,
        "timings": result.timings,
        "walk": walk,
        **session.device_stats,
    }
    out(record.summary())
    if result.solved:
        out(
            f"walk {result.animation.motion_duration:.1f} s  trajectory "
            f"{result.timings['trajectory']:.2f} s  animation {result.timings['animation']:.2f} s"
            f"  frames {result.animation.frames}"
        )
    outputs = Outputs()
    if json_file is not None:
        outputs.write("--json", json_file, record.as_run().write)
    if record_file is not None:
        outputs.write("--record", record_file, record.write)
    if html_file is not None and result.solved:
        scenes = [str(u) for u in problem.scene.urdfs]
        outputs.write("--html", html_file, lambda f: result.animation.save_html(f, scenes))
    elif html_file is not None:
        log.warning("not solved: no walk to show, %s not written", html_file)
    return outputs.run_exit_code(record)
