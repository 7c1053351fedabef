"""One HPP run, executed by the *HPP* interpreter (a separate venv): standalone script.

It imports only the standard library, numpy and HPP's own modules (``pyhpp``, HPP's
Pinocchio) — never hpp-irrt, whose Pinocchio is another build (loading both aborts with
``bad_alloc``). The runner starts it with ``LD_LIBRARY_PATH=<site-packages>/cmeel.prefix/lib``
and ``ROS_PACKAGE_PATH=<site-packages>/cmeel.prefix/share`` (the wheels' extension modules
have no RUNPATH)::

    python hpp_worker.py --probe                 # JSON: versions and planner names
    python hpp_worker.py JOB.json RESULT.json    # one run

The job (written by :mod:`hpp_irrt.bench.peers.hpp_peer`) holds the robot URDF, its root
joint, the obstacle URDFs, the translation bounds, start, goal, the validation step, the
planner name, the seed, the limits and the metric's rotation weight. The result holds the
solve time, roadmap size, the path's waypoints before and after HPP's ``RandomShortcut``,
and *dense samples of HPP's own path* (``Path.eval``, HPP's default steering method) for
the runner to re-check with hpp-irrt's checker.
"""

from __future__ import annotations

import ctypes
import json
import math
import sys
import time
import traceback

import numpy as np

PLANNERS = ("BiRRTPlanner", "DiffusingPlanner", "VisibilityPrmPlanner", "BiRrtStar", "kPrmStar")


def probe() -> dict:
    from importlib.metadata import version

    import pyhpp.core as core

    versions = {}
    for package in ("hpp-core", "hpp-python", "pin", "coal"):
        try:
            versions[package] = version(package)
        except Exception:  # noqa: BLE001 - report what is there
            versions[package] = "unknown"
    return {"versions": versions, "planners": [p for p in PLANNERS if hasattr(core, p)]}


def _distance(q0: np.ndarray, q1: np.ndarray, root_joint: str, w: float) -> float:
    """hpp-irrt's metric (translation, rotation weight × angle) between two configurations."""
    if root_joint == "freeflyer":
        dot = min(1.0, abs(float(np.dot(q0[3:7], q1[3:7]))))
        angle = 2.0 * math.acos(dot)
        return math.hypot(float(np.linalg.norm(q1[:3] - q0[:3])), w * angle)
    if root_joint == "planar":
        a0, a1 = math.atan2(q0[3], q0[2]), math.atan2(q1[3], q1[2])
        angle = abs(math.remainder(a1 - a0, 2 * math.pi))
        return math.hypot(float(np.linalg.norm(q1[:2] - q0[:2])), w * angle)
    return float(np.linalg.norm(q1 - q0))


def _waypoints(path) -> list[list[float]]:
    n = path.numberPaths()
    points = [np.asarray(path.pathAtRank(0).initial()).tolist()]
    for k in range(n):
        points.append(np.asarray(path.pathAtRank(k).end()).tolist())
    return points


def _dense(path, step: float, root_joint: str, w: float) -> list[list[float]]:
    """Samples of HPP's path every at most ``step`` of hpp-irrt's metric, ends included."""
    samples = [np.asarray(path.pathAtRank(0).initial()).tolist()]
    for k in range(path.numberPaths()):
        sub = path.pathAtRank(k)
        q0, q1 = np.asarray(sub.initial()), np.asarray(sub.end())
        n = max(1, math.ceil(_distance(q0, q1, root_joint, w) / step))
        t0, t1 = sub.timeRange().first, sub.timeRange().second
        for i in range(1, n + 1):
            q, ok = sub.eval(t0 + (t1 - t0) * i / n)
            samples.append(np.asarray(q).tolist())
    return samples


def run(job: dict) -> dict:
    import pyhpp.core as core
    from pinocchio import SE3
    from pyhpp.pinocchio import Device, urdf

    robot = Device("bench")
    root = job["root_joint"]
    hpp_joint = {"freeflyer": "freeflyer", "planar": "planar"}.get(root)
    if hpp_joint is None:
        raise ValueError(f"the HPP adapter supports freeflyer and planar root joints, not {root}")
    urdf.loadModel(robot, 0, "robot", hpp_joint, job["robot_urdf"], "", SE3.Identity())
    for i, scene in enumerate(job["scene_urdfs"]):
        urdf.loadModel(robot, 0, f"obstacles{i}", "anchor", scene, "", SE3.Identity())
    lower, upper = job["lower"], job["upper"]
    bounds = []
    for lo, hi in zip(lower, upper, strict=True):
        bounds += [float(lo), float(hi)]
    rotation_values = 4 if root == "freeflyer" else 2
    bounds += [-1.0001, 1.0001] * rotation_values
    robot.setJointBounds("robot/root_joint", bounds)

    problem = core.Problem(robot)
    problem.clearConfigValidations()
    problem.addConfigValidation("CollisionValidation")
    problem.addConfigValidation("JointBoundValidation")
    problem.pathValidation(core.DiscretizedCollision(robot, float(job["step"])))
    problem.initConfig(np.asarray(job["start"], dtype=float))
    problem.addGoalConfig(np.asarray(job["goal"], dtype=float))

    name = job["planner"]
    if not hasattr(core, name):
        raise ValueError(f"unknown HPP planner {name!r}; known: {', '.join(probe()['planners'])}")
    ctypes.CDLL("libc.so.6").srand(int(job["seed"]) + 1)  # HPP's shooter uses rand()
    planner = getattr(core, name)(problem)
    planner.timeOut(float(job["time_limit"]))
    if job.get("iteration_limit"):
        planner.maxIterations(int(job["iteration_limit"]))
    start = time.perf_counter()
    path, error = None, ""
    try:
        path = planner.solve()
    except Exception as exc:  # noqa: BLE001 - HPP reports failure by exception
        error = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    elapsed = time.perf_counter() - start
    try:
        nodes = len(planner.roadmap().nodes())
    except Exception:  # noqa: BLE001
        nodes = None
    result = {
        "solved": path is not None,
        "time": elapsed,
        "iterations": None,
        "nodes": nodes,
        "collision_checks": None,
        "collision_seconds": None,
        "termination": "solved" if path is not None else error,
        "waypoints_before": None,
        "waypoints": None,
        "dense": None,
        "shortcut_time": 0.0,
        "extra": {"hpp_length": None},
    }
    if path is not None:
        result["waypoints_before"] = _waypoints(path)
        optimizer = core.RandomShortcut(problem)
        optimizer.timeOut(float(job.get("shortcut_time_limit", 5.0)))
        t0 = time.perf_counter()
        try:
            optimized = optimizer.optimize(path)
        except Exception as exc:  # noqa: BLE001 - keep the planner's path
            result["extra"]["shortcut_error"] = str(exc)
            optimized = path
        result["shortcut_time"] = time.perf_counter() - t0
        result["waypoints"] = _waypoints(optimized)
        result["dense"] = _dense(
            optimized, float(job["recheck_step"]), root, float(job["rotation_weight"])
        )
        result["extra"]["hpp_length"] = optimized.length()
    return result


def main(argv: list[str]) -> int:
    if argv[:1] == ["--probe"]:
        print(json.dumps(probe()))
        return 0
    if len(argv) != 2:
        print("usage: hpp_worker.py --probe | JOB.json RESULT.json", file=sys.stderr)
        return 2
    with open(argv[0]) as f:
        job = json.load(f)
    try:
        result = run(job)
    except Exception:  # noqa: BLE001 - the runner records the reason
        result = {"error": traceback.format_exc(limit=3).strip().splitlines()[-1]}
    with open(argv[1], "w") as f:
        json.dump(result, f)
    return 0


if __name__ == "__main__":
    sys.stdout.flush()
    code = main(sys.argv[1:])
    sys.stdout.flush()
    sys.stderr.flush()
    import os

    os._exit(code)  # skip interpreter teardown (HPP's static destructors are slow)
