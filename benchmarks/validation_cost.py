"""Checks and time per edge: continuous validation against discretized, on the same edges.

    python benchmarks/validation_cost.py [--problems hole,silencer,apartment,apartment:bezier]
                                         [--edges 1024] [--rounds 40] [--threads 1]
                                         [--prefix longest|found|none]

Edges like a planner's, from trees grown by the problem's planners (continuous validation):

- ``extend``: from the nearest tree node toward a uniform sample, cut at ε (RRT's extension:
  most are blocked at their start, many end against an obstacle);
- ``connect``: from a node of RRT-Connect's start tree toward the nearest node of its goal
  tree, whole (long edges, often free far from the obstacles).

Each validation has its own checker (``--threads`` threads, 1 by default so that the timing
is the algorithm's, not the shared machine's): ``continuous`` (margin 0, certified),
``discretized`` certified (its margin ½·resolution·κ, today's former default) and
``discretized`` with margin 0 (uncertified). Edges are validated in batches of 32 (a planner's
round); times are the best of ``--repeat`` interleaved runs. ``calls/batch``: batched collision
calls per batch of 32 edges — the rounds of the search (times the margin levels of each
round, for the continuous validation), each with a fixed Python cost whatever its size: on
apartment's and doors' extensions, 27–43 for the continuous validation against about 5 for
the discretized one, where its time per edge goes. Ratios are continuous over each
discretized variant, measured in the same run. A last table gives what an HPP-style
distance-bound validation would pay per configuration: ``pin.computeDistances`` against one
batched boolean check, on the same configurations.

``--prefix`` is what each validation computes (``validate(paths, prefix)``): the longest
valid prefix (the default), the prefix up to the first contact found, or only the verdict
(``none``: goal links, joins, shortcuts, extensions that add no prefix); with ``none`` a
fourth row gives the continuous validation's older verdicts (``verdicts="gallop"``: the
prefix search stopped at its first hit) against its dichotomy.
"""

from __future__ import annotations

import argparse
import logging
import os
import platform
import time

import numpy as np
import pinocchio as pin

from hpp_irrt import RRT, RRTConnect, load_problem
from hpp_irrt.validation import (
    CollisionChecker,
    ContinuousOptions,
    ContinuousPathValidation,
    DiscretizedPathValidation,
    certified_margin,
)

log = logging.getLogger("validation_cost")
BATCH = 32


def grown(planner, rounds: int):
    planner.start_solve()
    for _ in range(rounds):
        planner.step()
    return planner


def extend_edges(problem, rounds: int, n: int, rng: np.random.Generator):
    """RRT's extensions: nearest node toward a uniform sample, cut at ε."""
    tree = grown(RRT(problem, seed=0), rounds).trees[0]
    samples = problem.space.sample(rng, n)
    near, _ = tree.nearest_many(samples)
    paths, joined, _ = problem.steering.toward(tree.nodes[near], samples)
    paths = paths.take(np.flatnonzero(joined))
    return paths.extract(np.zeros(len(paths)), np.minimum(paths.length, problem.extend_step))


def connect_edges(problem, rounds: int, n: int, rng: np.random.Generator):
    """RRT-Connect's connections: a start-tree node toward the nearest goal-tree node."""
    planner = grown(RRTConnect(problem, seed=0), rounds)
    start, goal = planner.trees
    nodes = start.nodes[rng.integers(0, len(start), n)]
    near, _ = goal.nearest_many(nodes)
    paths, joined, _ = planner.tree_steering(1).toward(goal.nodes[near], nodes)
    return paths.take(np.flatnonzero(joined))


def validations(problem, threads: int, prefix: str) -> dict:
    space, geometry, res = problem.space, problem.geometry_model, problem.resolution
    margin = certified_margin(res, space.point_speed)

    def checker(m: float) -> CollisionChecker:
        return CollisionChecker(space, geometry, m, n_threads=threads)

    found = {
        "continuous": ContinuousPathValidation(checker(0.0), res),
        "discretized certified": DiscretizedPathValidation(checker(margin), res),
        "discretized margin 0": DiscretizedPathValidation(checker(0.0), res),
    }
    if prefix == "none":
        gallop = ContinuousOptions(verdicts="gallop")
        found["continuous gallop"] = ContinuousPathValidation(checker(0.0), res, gallop)
    return found


def measure(validation, paths, repeat: int, prefix: str) -> tuple[float, float, float, np.ndarray]:
    """(checks per edge, best seconds per edge, batched collision calls per batch, valid
    prefix) in planner-sized batches. The calls per batch are the rounds of the validation's
    search (times the margin levels of a round, for the continuous one): each costs a fixed
    Python overhead, whatever its size."""
    stats = validation.checker.stats
    best, t = np.inf, None
    batches = -(-len(paths) // BATCH)
    for _ in range(repeat):
        stats.reset()
        start = time.perf_counter()
        t = np.concatenate(
            [
                validation.validate(paths.take(np.arange(i, min(i + BATCH, len(paths)))), prefix).t
                for i in range(0, len(paths), BATCH)
            ]
        )
        best = min(best, time.perf_counter() - start)
    return stats.checks / len(paths), best / len(paths), stats.batch_calls / batches, t


def distance_cost(problem, paths, threads: int, n: int = 200) -> tuple[float, float]:
    """Seconds per configuration: pin.computeDistances (one call each) and a batched check."""
    Q = paths.eval(np.arange(min(n, len(paths))), 0.5 * paths.length[:n])
    model, geometry = problem.space.model, problem.geometry_model
    data, gdata = model.createData(), geometry.createData()
    start = time.perf_counter()
    for q in Q:
        pin.computeDistances(model, data, geometry, gdata, q)
    distances = (time.perf_counter() - start) / len(Q)
    checker = CollisionChecker(problem.space, geometry, 0.0, n_threads=threads)
    start = time.perf_counter()
    checker.collisions(Q)
    return distances, (time.perf_counter() - start) / len(Q)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--problems", default="hole,silencer,apartment,apartment:bezier")
    parser.add_argument("--edges", type=int, default=1024, help="edges of each kind")
    parser.add_argument("--rounds", type=int, default=40, help="planner steps growing trees")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--prefix", default="longest", choices=["longest", "found", "none"])
    args = parser.parse_args()
    logging.basicConfig(level=logging.WARNING)
    print(
        f"{os.cpu_count()} cores, {platform.processor() or platform.machine()}, "
        f"pin {pin.__version__}; {args.edges} edges of each kind, batches of {BATCH}, "
        f"{args.threads} thread(s), best of {args.repeat}, prefix={args.prefix!r}"
    )
    header = (
        f"{'problem':18s} {'edges':8s} {'validation':22s} {'checks/edge':>11s} "
        f"{'us/edge':>9s} {'calls/batch':>11s} {'valid':>6s} {'mean t/L':>8s} {'checks x':>8s} "
        f"{'time x':>7s}"
    )
    print(header)
    costs = []
    for entry in args.problems.split(","):
        name, _, steering = entry.partition(":")
        options = {"steering": steering, "distance": "forward"} if steering else {}
        problem = load_problem(name, **options)
        rng = np.random.default_rng(args.seed)
        for kind, make in (("extend", extend_edges), ("connect", connect_edges)):
            paths = make(problem, args.rounds, args.edges, rng)
            found = {}
            for label, validation in validations(problem, args.threads, args.prefix).items():
                found[label] = measure(validation, paths, args.repeat, args.prefix)
            checks, seconds, _, _ = found["continuous"]
            for label, (c, s, calls, t) in found.items():
                ratios = "" if label == "continuous" else f"{checks / c:8.2f} {seconds / s:7.2f}"
                fraction = np.mean(np.where(paths.length > 0, t / paths.length, 1.0))
                print(
                    f"{entry:18s} {kind:8s} {label:22s} {c:11.1f} {s * 1e6:9.1f} {calls:11.1f} "
                    f"{np.mean(t >= paths.length):6.0%} {fraction:8.2f} {ratios}"
                )
            costs.append((entry, distance_cost(problem, paths, args.threads)))
    print("ratios: continuous over each other row, on the same edges (< 1: continuous is cheaper)")
    print(f"\n{'problem':18s} {'computeDistances us':>20s} {'batched check us':>17s} {'x':>6s}")
    for entry, (exact, boolean) in costs[::2]:
        print(f"{entry:18s} {exact * 1e6:20.1f} {boolean * 1e6:17.1f} {exact / boolean:6.1f}")


if __name__ == "__main__":
    main()
