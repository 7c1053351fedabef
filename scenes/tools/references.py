"""Find and improve ``[reference]`` paths: plan, shorten, then push away from the obstacles.

``python scenes/tools/references.py PROBLEM [--plan SECONDS] [--replan I:J] [--simplify D]
[--rounds N]`` starts from the problem's ``[reference]`` (or, with ``--plan``, from a
margin-free RRT-Connect path, shortened by random shortcuts; with ``--replan I:J`` too,
only the part of the reference between its waypoints I and J is planned again, for a
scene changed after the reference was found; ``--planner rrt`` plans with plain RRT, which
finds long narrow passages RRT-Connect misses; ``--waypoints FILE.npy`` starts from saved
waypoints, e.g. a path saved by ``scenes/tools/calibrate.py --paths``), drops the
waypoints it can while keeping a clearance ``D`` (:func:`simplify`), then raises the path's
smallest clearance by moving one waypoint at a time (:func:`maximize_clearance`), and
prints the waypoints as TOML (``{xyz, rpy}`` for a free flyer, ``{xy, theta}`` for a planar root)
with the clearance reached. Paper over nothing: verify the result with
``scenes/tools/verify.py``, which samples the same geodesics.
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path as FilePath

import numpy as np
import pinocchio as pin

from hpp_irrt import (
    RRT,
    CollisionChecker,
    Path,
    Problem,
    RandomShortcut,
    RRTConnect,
    load_problem,
)
from hpp_irrt.problem import Query

sys.path.insert(0, str(FilePath(__file__).resolve().parent))

from verify import dense_samples, smallest_distance  # noqa: E402

log = logging.getLogger(__name__)


def segment_clearance(problem: Problem, checker: CollisionChecker, a, b, mm: float) -> float:
    """Smallest distance (signed) along the geodesic ``a → b``, samples at most 1 mm apart."""
    Q = dense_samples(problem, np.array([a, b]), mm)
    return smallest_distance(checker, Q, mm)[1]


def maximize_clearance(
    problem: Problem,
    waypoints: np.ndarray,
    rounds: int = 500,
    seed: int = 0,
    sigma: float | None = None,
    mm: float = 0.001,
    max_waypoints: int = 16,
) -> tuple[np.ndarray, float]:
    """Raise the smallest clearance of a path by random moves of one waypoint at a time.

    At each round the waypoint at either end of the segment of smallest clearance moves by
    a random tangent vector (``sigma`` metres of metric, rotations weighted by the space's
    rotation weight); the move is kept when the smallest clearance of the two segments it
    changes grows. A segment that resists ``patience`` moves is split at its middle (up to
    ``max_waypoints``). Ends stay fixed. Returns the waypoints and their clearance.
    """
    rng = np.random.default_rng(seed)
    space = problem.space
    checker = CollisionChecker(space, problem.geometry_model, security_margin=0.0)
    W = [np.array(w) for w in waypoints]
    sigma = sigma if sigma is not None else 0.02 * problem.radius
    weights = space.tangent_weights
    mins = [segment_clearance(problem, checker, W[k], W[k + 1], mm) for k in range(len(W) - 1)]
    failures = 0
    patience = 40
    for _ in range(rounds):
        k = int(np.argmin(mins))
        movable = [i for i in (k, k + 1) if 0 < i < len(W) - 1]
        if failures >= patience and len(W) < max_waypoints:
            middle = space.interpolate(W[k], W[k + 1], 0.5)
            W.insert(k + 1, middle)
            mins[k : k + 1] = [
                segment_clearance(problem, checker, W[k], W[k + 1], mm),
                segment_clearance(problem, checker, W[k + 1], W[k + 2], mm),
            ]
            failures = 0
            continue
        if not movable:
            failures = patience
            continue
        i = int(rng.choice(movable))
        step = sigma * rng.standard_normal(space.nv) / weights
        candidate = space.integrate(W[i], step)
        if not space.within_bounds(candidate)[0]:
            failures += 1
            continue
        before = min(mins[i - 1], mins[i])
        new = [
            segment_clearance(problem, checker, W[i - 1], candidate, mm),
            segment_clearance(problem, checker, candidate, W[i + 1], mm),
        ]
        if min(new) > before:
            W[i] = candidate
            mins[i - 1], mins[i] = new
            failures = 0
        else:
            failures += 1
    return np.array(W), float(min(mins))


def simplify(problem: Problem, waypoints: np.ndarray, keep: float, mm: float = 0.001) -> np.ndarray:
    """Drop waypoints while every geodesic that replaces them keeps ``keep`` of clearance."""
    checker = CollisionChecker(problem.space, problem.geometry_model, security_margin=0.0)
    W = [np.array(w) for w in waypoints]
    i = 0
    while i + 2 < len(W):
        if segment_clearance(problem, checker, W[i], W[i + 2], mm) >= keep:
            del W[i + 1]
        else:
            i += 1
    return np.array(W)


#: planners ``--planner`` may name
PLANNERS = {"rrtconnect": RRTConnect, "rrt": RRT}


def planned(
    problem: Problem,
    seconds: float,
    seed: int,
    query: Query | None = None,
    planner: str = "rrtconnect",
) -> np.ndarray:
    """Waypoints of a margin-free path of ``planner`` (for ``query``, default the problem's),
    shortened by random shortcuts."""
    solution = PLANNERS[planner](problem, seed=seed, query=query).solve(time_limit=seconds)
    if not solution.solved:
        raise SystemExit(f"{problem.name}: {planner} found no path in {seconds} s")
    return RandomShortcut(problem, seed=seed).optimize(solution.path).waypoints


def replanned(
    problem: Problem, span: str, seconds: float, seed: int, planner: str = "rrtconnect"
) -> np.ndarray:
    """The problem's reference with its part between waypoints ``I:J`` planned again."""
    reference = problem.reference
    if reference is None:
        raise SystemExit(f"{problem.name}: no [reference] to replan part of")
    i, j = (int(k) for k in span.split(":"))
    if not 0 <= i < j < len(reference):
        raise SystemExit(
            f"{problem.name}: --replan {span}: need 0 <= I < J < {len(reference)} waypoints"
        )
    query = problem.make_query(reference[i], reference[j])
    middle = planned(problem, seconds, seed, query, planner)
    return np.vstack([reference[:i], middle, reference[j + 1 :]])


def toml_waypoints(problem: Problem, waypoints: np.ndarray) -> str:
    """The waypoints as the lines of a TOML ``waypoints = [...]`` array."""
    lines = []
    for q in waypoints:
        if problem.root_joint == "freeflyer":
            placement = pin.XYZQUATToSE3(q)
            xyz = ", ".join(f"{v:.4f}" for v in placement.translation)
            rpy = ", ".join(f"{v:.4f}" for v in pin.rpy.matrixToRpy(placement.rotation))
            lines.append(f"  {{xyz = [{xyz}], rpy = [{rpy}]}},")
        elif problem.root_joint == "planar":
            theta = float(np.arctan2(q[3], q[2]))
            lines.append(f"  {{xy = [{q[0]:.4f}, {q[1]:.4f}], theta = {theta:.4f}}},")
        else:
            lines.append(f"  {{xy = [{q[0]:.4f}, {q[1]:.4f}]}},")
    return "waypoints = [\n" + "\n".join(lines) + "\n]"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("problem")
    parser.add_argument("--plan", type=float, default=None, help="plan for this long first")
    parser.add_argument(
        "--replan", default=None, metavar="I:J", help="with --plan: only waypoints I to J"
    )
    parser.add_argument("--planner", choices=sorted(PLANNERS), default="rrtconnect")
    parser.add_argument("--waypoints", type=FilePath, default=None, help="start from these")
    parser.add_argument("--rounds", type=int, default=500)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--unit", type=float, default=1.0, help="metres per length unit")
    parser.add_argument(
        "--simplify", type=float, default=None, help="first drop waypoints keeping this clearance"
    )
    args = parser.parse_args(argv)
    problem = load_problem(args.problem, security_margin=0.0)
    problem.checker.threads = 1  # the machine is shared
    if args.waypoints is not None:
        path = Path(problem.space, np.load(args.waypoints))
        waypoints = RandomShortcut(problem, seed=args.seed).optimize(path).waypoints
    elif args.plan and args.replan:
        waypoints = replanned(problem, args.replan, args.plan, args.seed, args.planner)
    elif args.plan:
        waypoints = planned(problem, args.plan, args.seed, planner=args.planner)
    else:
        waypoints = problem.reference
    mm = 0.001 / args.unit
    if args.simplify is not None:
        waypoints = simplify(problem, waypoints, args.simplify, mm)
    waypoints, clearance = maximize_clearance(problem, waypoints, args.rounds, args.seed, mm=mm)
    sys.stdout.write(f"# smallest clearance {clearance / mm:.1f} mm\n")
    sys.stdout.write(toml_waypoints(problem, waypoints) + "\n")


if __name__ == "__main__":
    main()
