"""``hpp-irrt animate``: whole-body walking animation of a planned root path.

``hpp-irrt animate --path RUN.json --html WALK.html`` reads the run record written by
``hpp-irrt plan`` (keys ``path``: list of configurations, ``nq``, ``root_joint``,
``scene_urdfs``), times its root path with TOPPRA under the gait library's limits, animates
the ``human`` model along it and writes a standalone meshcat replay with the scene's
obstacles, the root path and the footprints.

Root joints: ``planar`` (x, y, θ) is animated as is; ``translation2d`` (x, y) gets its
heading from the walking direction (the character walks forwards); any other root
(``freeflyer``) is rejected with an error.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path

from ..errors import HppIrrtError
from .controller import ControllerOptions
from .errors import RootPathError
from .gait_library import load_or_build
from .human import HumanModel
from .pipeline import AnimateOptions, animate

log = logging.getLogger(__name__)


def add_animate_parser(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``animate`` subcommand to an argparse ``subparsers`` object."""
    p = subparsers.add_parser(
        "animate",
        help="whole-body walking animation of the human model along a planned root path",
        description=__doc__.split("\n\n")[1] if __doc__ else None,
    )
    p.add_argument("--path", required=True, type=Path, help="run record (JSON) of `hpp-irrt plan`")
    p.add_argument("--html", required=True, type=Path, help="standalone meshcat replay to write")
    p.add_argument(
        "--seed",
        type=int,
        default=0,
        help="accepted for uniformity; the animation is deterministic",
    )
    p.add_argument("--fps", type=float, default=30.0, help="frames per second (default 30)")
    p.add_argument("--no-scene", action="store_true", help="do not draw the scene's obstacles")
    p.add_argument(
        "--rebuild-library", action="store_true", help="rebuild the cached gait sample library"
    )
    p.set_defaults(func=run_animate)


def _read_record(file: Path) -> dict:
    try:
        data = json.loads(file.read_text())
    except OSError as exc:
        raise RootPathError(f"cannot read the run record {file}: {exc}") from exc
    except json.JSONDecodeError as exc:
        raise RootPathError(f"run record {file} is not valid JSON: {exc}") from exc
    if not isinstance(data, dict) or "path" not in data:
        raise RootPathError(f"run record {file} has no 'path' key")
    if not data["path"]:
        raise RootPathError(f"run record {file} has an empty path (was the problem solved?)")
    return data


def run_animate(args: argparse.Namespace) -> int:
    """Run ``hpp-irrt animate``; returns the process exit code (0 ok, 2 bad input)."""
    try:
        data = _read_record(args.path)
        root_joint = data.get("root_joint", "planar")
        if root_joint not in ("planar", "translation2d"):
            raise RootPathError(
                f"{args.path}: cannot animate a path whose root joint is {root_joint!r}; "
                "`hpp-irrt animate` needs a planar (x, y, θ) or translation2d (x, y) problem"
            )
        human = HumanModel()
        library = load_or_build(human=human, rebuild=args.rebuild_library)
        options = AnimateOptions(controller=ControllerOptions(fps=args.fps))
        anim = animate(
            data["path"], library=library, human=human, options=options, root_joint=root_joint
        )
        scenes = []
        if not args.no_scene:
            for urdf in data.get("scene_urdfs", []):
                if Path(urdf).is_file():
                    scenes.append(urdf)
                else:
                    log.warning("scene URDF %s not found: not drawn", urdf)
        out = anim.save_html(args.html, scene_urdfs=scenes)
    except HppIrrtError as exc:
        log.error("%s", exc)
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(
        f"animated {anim.motion_duration:.2f} s of walking ({anim.frames} frames, "
        f"{len(anim.footsteps)} footsteps) in {anim.compute_time + anim.trajectory_time:.2f} s; "
        f"wrote {out}"
    )
    return 0
