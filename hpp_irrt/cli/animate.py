"""``hpp-irrt animate``: whole-body walking animation of a planned root path.

``hpp-irrt animate --path RUN.json --html WALK.html`` reads the run record written by
``hpp-irrt plan --json`` (or ``interactive --json``) on a planar problem, times its root path
with TOPPRA under the gait library's limits, animates the ``human`` model along it and
writes a standalone meshcat replay with the scene's obstacles, the root path and the
footprints.

Root joints: ``planar`` (x, y, θ) is animated as is; ``translation2d`` (x, y) gets its
heading from the walking direction (the character walks forwards); any other root
(``freeflyer``) is refused with an error.
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

from .common import (
    EXIT_OK,
    CliError,
    Outputs,
    add_quiet_argument,
    check_output_file,
    out,
    positive_float,
    seed,
)

log = logging.getLogger(__name__)

ANIMATABLE = ("planar", "translation2d")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "animate",
        help="whole-body walking animation of the human model along a planned root path",
        description=__doc__.split("\n\n")[1],
    )
    p.add_argument("--path", required=True, type=Path, help="run record (JSON) of `hpp-irrt plan`")
    p.add_argument("--html", required=True, type=Path, help="standalone meshcat replay to write")
    p.add_argument(
        "--seed", type=seed, default=0, help="accepted for uniformity (deterministic animation)"
    )
    p.add_argument("--fps", type=positive_float, default=30.0, help="frames per second")
    p.add_argument("--no-scene", action="store_true", help="do not draw the scene's obstacles")
    p.add_argument(
        "--rebuild-library", action="store_true", help="rebuild the cached gait sample library"
    )
    add_quiet_argument(p)
    p.set_defaults(func=run)


def read_root_path(file: Path):
    """The run record of ``file``, checked to hold a root path the character can walk."""
    from ..records import Record

    record = Record.read(file)
    if record.root_joint not in ANIMATABLE:
        raise CliError(
            f"{file}: cannot animate a path whose root joint is {record.root_joint!r}; "
            "`hpp-irrt animate` needs a planar (x, y, θ) or translation2d (x, y) problem, "
            "e.g. `hpp-irrt plan --problem apartment --json RUN.json`"
        )
    if not record.path:
        raise CliError(f"{file}: the record has an empty path (was the problem solved?)")
    return record


def scene_files(record, file: Path) -> list[Path]:
    """The record's scene URDFs; one that moved is looked for next to the record."""
    scenes = []
    for entry in record.scene_urdfs:
        urdf = Path(entry)
        beside = file.parent / urdf.name
        if urdf.is_file():
            scenes.append(urdf)
        elif beside.is_file():
            scenes.append(beside)
        else:
            log.warning("scene URDF %s not found (nor %s): not drawn", urdf, beside)
    return scenes


def recorded_problem(record):
    """The record's problem (to rebuild its local paths and check the walk against the
    scene), or ``None`` with a warning when it cannot be loaded any more."""
    from ..errors import HppIrrtError

    try:
        problem = record.load_problem()
        record.check_problem(problem)
    except HppIrrtError as exc:
        log.warning("the walk is not checked against the scene: %s", exc)
        return None
    return problem


def run(args: argparse.Namespace) -> int:
    from ..locomotion.controller import ControllerOptions
    from ..locomotion.gait_library import load_or_build
    from ..locomotion.human import HumanModel
    from ..locomotion.pipeline import AnimateOptions, animate

    html_file = check_output_file("--html", args.html)
    record = read_root_path(args.path)
    human = HumanModel()
    library = load_or_build(human=human, rebuild=args.rebuild_library)
    options = AnimateOptions(controller=ControllerOptions(fps=args.fps))
    problem, path = recorded_problem(record), record.path
    if problem is not None:
        path = record.path_object(problem)  # the planned local paths (straight or Bézier)
    elif record.path_params:
        raise CliError(
            f"{args.path}: its path is made of {record.local_path.get('kind')} curves and its "
            "problem cannot be loaded to rebuild them (see the warning above)"
        )
    anim = animate(
        path,
        library=library,
        human=human,
        options=options,
        root_joint=record.root_joint,
        problem=problem,
    )
    scenes = [] if args.no_scene else scene_files(record, args.path)
    out(
        f"animated {anim.motion_duration:.2f} s of walking ({anim.frames} frames, "
        f"{len(anim.footsteps)} footsteps) in {anim.compute_time + anim.trajectory_time:.2f} s"
    )
    outputs = Outputs()
    outputs.write("--html", html_file, lambda f: anim.save_html(f, scene_urdfs=scenes))
    return outputs.exit_code(EXIT_OK)
