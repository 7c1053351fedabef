"""Verify the ``[reference]`` and ``[guide]`` of shipped problems, margin-free.

Run ``python scenes/tools/verify.py slot crate ...`` (no argument: every problem listed in
:data:`LENGTH_UNITS`). For each problem it prints:

* the clearance of the start and of the goal (Coal distances);
* the ``[reference]`` path sampled along the planner's geodesic (``problem.space``, R³ × SO(3)
  or R² × SO(2)) so densely that no point of the robot moves more than 1 mm between two
  samples (which also keeps every rotation step under 0.5°), every sample checked with NO
  security margin, and its smallest clearance (where, and between which geometries);
* whether the reference is also valid with the *certified* security margin of discretized
  validation, ½·resolution·κ (every sample farther than that margin from the obstacles):
  the problem's default validation is continuous and margin-free, but a path valid with
  that margin also validates with ``validation = "discretized"`` (and with peers
  checking at ``resolution`` with that margin);
* the ``[guide]``: its smallest clearance and its deepest collision (a guide may graze).

Lengths are in the problem's units: :data:`LENGTH_UNITS` gives the metres per unit of each
problem (0.01 for the problems in centimetres), from which 1 mm is expressed.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass

import numpy as np

from hpp_irrt import CollisionChecker, Path, Problem, load_problem
from hpp_irrt.validation.discretized import certified_margin

#: metres per length unit of each problem this script verifies
LENGTH_UNITS = {
    "slot": 1.0,
    "crate": 1.0,
    "doors": 1.0,
    "puzzle_mesh": 0.01,
    "silencer_hard": 1.0,
    "silencer_tight": 1.0,
    "silencer_tight6": 1.0,
    "silencer_tight7": 1.0,
    "silencer_luggage": 1.0,
    "hole_x100": 0.01,
    "silencer_x100": 0.01,
}

#: largest rotation between two samples, radians
MAX_ROTATION_STEP = math.radians(0.5)

#: distances are first computed every STRIDE samples (see :func:`smallest_distance`)
STRIDE = 16


def dense_step(problem: Problem, max_motion: float) -> float:
    """Metric step along which no robot point moves more than ``max_motion`` and no
    rotation exceeds :data:`MAX_ROTATION_STEP` (straight paths: κ per metre of metric)."""
    return min(max_motion / problem.space.point_speed, MAX_ROTATION_STEP * problem.rotation_weight)


def dense_samples(problem: Problem, waypoints: np.ndarray, max_motion: float) -> np.ndarray:
    """Samples of the straight (geodesic) path through ``waypoints`` (see :func:`dense_step`)."""
    return Path(problem.space, waypoints).sample(dense_step(problem, max_motion))


@dataclass
class PathCheck:
    """A path re-checked densely: samples, collisions, and its smallest clearance."""

    samples: int
    colliding: int  # samples in collision with no security margin
    clearance: float  # smallest distance to the obstacles (0 in penetration for meshes)
    depth: float  # deepest penetration found among colliding samples (>= 0)
    at: int  # index of the sample of smallest clearance
    pair: tuple[str, str]  # the geometries realising it
    certified: bool  # every sample farther than the discretized validation's margin


def smallest_distance(checker: CollisionChecker, Q: np.ndarray, max_motion: float) -> int:
    """Index of the sample of ``Q`` nearest to the obstacles (Coal signed distances).

    Between consecutive samples no robot point moves more than ``max_motion``, so distances
    change by at most that much per sample: distances are computed every ``STRIDE`` samples,
    then at every sample of the windows that may still hold a smaller one (exact minimum,
    a fraction of the distance queries)."""
    stride = STRIDE
    coarse = np.arange(0, len(Q), stride)
    distances = np.full(len(Q), np.inf)
    distances[coarse] = [checker.clearance(Q[i]).distance for i in coarse]
    bound = distances[coarse] - stride / 2.0 * max_motion  # lower bound in each window
    for k in np.argsort(bound):
        if bound[k] >= distances.min():
            break
        window = np.arange(
            max(0, coarse[k] - stride // 2), min(len(Q), coarse[k] + stride // 2 + 1)
        )
        todo = window[np.isinf(distances[window])]
        distances[todo] = [checker.clearance(Q[i]).distance for i in todo]
    return int(np.argmin(distances)), float(distances.min())


def check_path(problem: Problem, waypoints: np.ndarray, max_motion: float) -> PathCheck:
    """Re-check ``waypoints`` densely with no security margin, and find their clearance."""
    Q = dense_samples(problem, waypoints, max_motion)
    checker = CollisionChecker(problem.space, problem.geometry_model, security_margin=0.0)
    hits = checker.collisions(Q) | ~problem.space.within_bounds(Q)
    at, distance = smallest_distance(checker, Q, max_motion)
    nearest = checker.clearance(Q[at])
    return PathCheck(
        samples=len(Q),
        colliding=int(hits.sum()),
        clearance=distance,
        depth=max(0.0, -distance) if hits.any() else 0.0,
        at=at,
        pair=(nearest.robot_geometry, nearest.obstacle_geometry),
        certified=bool(not hits.any() and distance > discretized_margin(problem)),
    )


def discretized_margin(problem: Problem) -> float:
    """The certified security margin of discretized validation at the problem's resolution."""
    return certified_margin(problem.resolution, problem.space.point_speed)


def report(name: str) -> str:
    """The verification text of one problem."""
    unit = LENGTH_UNITS.get(name, 1.0)
    mm = 0.001 / unit
    problem = load_problem(name)
    free = load_problem(name, security_margin=0.0)
    lines = [
        f"{name}: resolution {problem.resolution:g}, extend_step {problem.extend_step:g}, "
        f"margin {problem.security_margin / mm:.2f} mm ({problem.path_validation.kind} "
        f"validation), discretized validation's certified margin "
        f"{discretized_margin(problem) / mm:.2f} mm, "
        f"point speed {problem.space.point_speed:.3f}, rotation weight "
        f"{problem.rotation_weight:.4g} (units of {unit:g} m)"
    ]
    for what, q in (("start", free.q_start), ("goal", free.q_goal)):
        c = free.checker.clearance(q)
        lines.append(
            f"  {what} clearance {c.distance / mm:.1f} mm "
            f"({c.robot_geometry} - {c.obstacle_geometry})"
        )
    for what, waypoints in (("reference", free.reference), ("guide", free.guide)):
        if waypoints is None:
            lines.append(f"  no [{what}]")
            continue
        check = check_path(problem, waypoints, mm)
        verdict = (
            "collision free" if check.colliding == 0 else f"{check.colliding} colliding samples"
        )
        lines.append(
            f"  {what}: {len(waypoints)} waypoints, {check.samples} samples, {verdict}, "
            f"min clearance {check.clearance / mm:.1f} mm at sample {check.at} "
            f"({check.pair[0]} - {check.pair[1]}), deepest collision {check.depth / mm:.1f} mm, "
            f"{'valid' if check.certified else 'NOT valid'} with the discretized margin"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("problems", nargs="*", default=list(LENGTH_UNITS))
    args = parser.parse_args(argv)
    for name in args.problems:
        sys.stdout.write(report(name) + "\n")


if __name__ == "__main__":
    main()
