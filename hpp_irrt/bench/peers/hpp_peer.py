"""HPP on our problems, from *our* interpreter: find HPP's venv, write a job, read the result.

HPP (``hpp-python``, ``hpp-core`` from PyPI, ~1.3 GB, with its own Pinocchio 4.1) lives in a
**separate** virtual environment: two Pinocchio builds in one process abort. The run itself
is :mod:`hpp_irrt.bench.peers.hpp_worker`, a standalone script executed by that
environment's interpreter with ``LD_LIBRARY_PATH`` and ``ROS_PACKAGE_PATH`` pointing into its
``cmeel.prefix`` — set for that subprocess only, never in our own environment.

The interpreter is ``--hpp-python PATH``, else ``$HPP_IRRT_HPP_PYTHON``; without one, HPP
planners are skipped with a message saying what to install.

Same problem as ours
    The same robot and obstacle URDFs, bounds, start and goal; HPP's
    ``DiscretizedCollision`` path validation with the problem's resolution as step (in HPP's
    own weighed distance, whose rotation weight is also a body radius); collision and
    joint-bound configuration validation. pyhpp does not expose the collision validation's
    security margins, so the margin is applied by **inflating the robot's collision
    primitives** by it (boxes grow by 2·margin per side, spheres and cylinders by margin):
    a superset of the margin's Minkowski sum, slightly stricter than ours at box corners.
    Collision *meshes* cannot be inflated: they are kept, and the run's record says so.
    Planners keep HPP's defaults otherwise (steering method, extension steps).
"""

from __future__ import annotations

import functools
import json
import logging
import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

from ...model import resolve_uri
from ...problem import Problem
from ...resources import package_dirs

log = logging.getLogger(__name__)

#: Environment variable naming the HPP interpreter.
ENV_VAR = "HPP_IRRT_HPP_PYTHON"
WORKER = Path(__file__).with_name("hpp_worker.py")


def interpreter(option: str | None = None) -> str | None:
    """The HPP interpreter: ``option``, else ``$HPP_IRRT_HPP_PYTHON``, else ``None``."""
    return option or os.environ.get(ENV_VAR) or None


@functools.lru_cache(maxsize=8)
def environment(python: str) -> dict[str, str]:
    """The environment of HPP workers run by ``python`` (its cmeel lib and share folders)."""
    out = subprocess.run(
        [python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        capture_output=True,
        text=True,
        timeout=60,
        env={k: v for k, v in os.environ.items() if k != "LD_LIBRARY_PATH"},
    )
    if out.returncode != 0:
        raise RuntimeError(f"{python} does not run: {out.stderr.strip()[-300:]}")
    prefix = Path(out.stdout.strip()) / "cmeel.prefix"
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "LD_LIBRARY_PATH")}
    env["LD_LIBRARY_PATH"] = str(prefix / "lib")
    env["ROS_PACKAGE_PATH"] = str(prefix / "share")
    env["PYTHONNOUSERSITE"] = "1"
    return env


@functools.lru_cache(maxsize=8)
def _probe(python: str) -> tuple[bool, str, str]:
    try:
        env = environment(python)
        out = subprocess.run(
            [python, str(WORKER), "--probe"], capture_output=True, text=True, timeout=120, env=env
        )
    except (OSError, RuntimeError, subprocess.TimeoutExpired) as exc:
        return False, f"the HPP interpreter {python} cannot be used: {exc}", ""
    if out.returncode != 0:
        tail = (out.stderr.strip().splitlines() or ["no output"])[-1]
        return False, f"{python} cannot import pyhpp.core: {tail}", ""
    return True, "", out.stdout.strip().splitlines()[-1]


def available(python: str | None) -> tuple[bool, str]:
    """Whether HPP can be run with ``python`` (and, if not, why and what to install)."""
    if not python:
        return False, f"no HPP interpreter given (--hpp-python PATH or ${ENV_VAR})"
    if not Path(python).exists():
        return False, f"the HPP interpreter {python} does not exist"
    ok, reason, _ = _probe(python)
    return ok, reason


def probe(python: str) -> dict[str, Any]:
    """Versions and planner names reported by the HPP environment (``{}`` if unusable)."""
    ok, _, text = _probe(python)
    return json.loads(text) if ok else {}


# -- jobs --------------------------------------------------------------------------------------


def _inflate(geometry: ET.Element, margin: float) -> bool:
    """Grow a URDF collision primitive by ``margin``; ``False`` for a mesh (left as is)."""
    shape = next(iter(geometry), None)
    if shape is None:
        return True
    if shape.tag == "box":
        sizes = [float(v) + 2.0 * margin for v in shape.get("size", "").split()]
        shape.set("size", " ".join(f"{v:.9g}" for v in sizes))
    elif shape.tag == "sphere":
        shape.set("radius", f"{float(shape.get('radius')) + margin:.9g}")
    elif shape.tag == "cylinder":
        shape.set("radius", f"{float(shape.get('radius')) + margin:.9g}")
        shape.set("length", f"{float(shape.get('length')) + 2.0 * margin:.9g}")
    else:
        return False
    return True


def portable_urdf(source: Path, target: Path, margin: float = 0.0) -> list[str]:
    """Copy ``source`` to ``target`` with absolute mesh paths and collision primitives
    inflated by ``margin``; returns the collision meshes that could not be inflated."""
    tree = ET.parse(source)
    dirs = package_dirs()
    not_inflated = []
    for link in tree.getroot().iter("link"):
        for kind in ("visual", "collision"):
            for element in link.iter(kind):
                geometry = element.find("geometry")
                if geometry is None:
                    continue
                mesh = geometry.find("mesh")
                if mesh is not None:
                    found = resolve_uri(mesh.get("filename", ""), source.parent, dirs)
                    if found is not None:
                        mesh.set("filename", str(Path(found).resolve()))
                if kind == "collision" and margin > 0 and not _inflate(geometry, margin):
                    not_inflated.append(f"{link.get('name')}: {mesh.get('filename', '?')}")
    target.parent.mkdir(parents=True, exist_ok=True)
    tree.write(target)
    return not_inflated


def write_job(
    problem: Problem,
    folder: Path,
    planner: str,
    seed: int,
    time_limit: float,
    iteration_limit: int | None = None,
    recheck_finer: int = 10,
) -> Path:
    """The job file of one HPP run on ``problem`` (URDFs copied beside it)."""
    folder.mkdir(parents=True, exist_ok=True)
    robot = folder / "robot.urdf"
    meshes = portable_urdf(problem.robot.urdf, robot, problem.security_margin)
    scenes = []
    for i, scene in enumerate(problem.scene.urdfs):
        target = folder / f"scene{i}.urdf"
        portable_urdf(Path(scene), target)
        scenes.append(str(target))
    dims = 3 if problem.root_joint == "freeflyer" else 2
    job = {
        "robot_urdf": str(robot),
        "root_joint": problem.root_joint,
        "scene_urdfs": scenes,
        "lower": problem.space.lower[:dims].tolist(),
        "upper": problem.space.upper[:dims].tolist(),
        "start": problem.q_start.tolist(),
        "goal": problem.q_goal.tolist(),
        "step": problem.resolution,
        "rotation_weight": problem.rotation_weight,
        "recheck_step": problem.resolution / recheck_finer,
        "planner": planner,
        "seed": int(seed),
        "time_limit": float(time_limit),
        "iteration_limit": iteration_limit,
        "shortcut_time_limit": max(1.0, 0.25 * float(time_limit)),
        "margin_by_inflation": problem.security_margin,
        "meshes_not_inflated": meshes,
    }
    file = folder / "job.json"
    file.write_text(json.dumps(job, indent=1))
    return file


def command(python: str, job: Path, result: Path) -> list[str]:
    return [python, str(WORKER), str(job), str(result)]


if __name__ == "__main__":  # pragma: no cover - manual check: python -m ... PYTHON
    print(available(sys.argv[1] if len(sys.argv) > 1 else interpreter()))
