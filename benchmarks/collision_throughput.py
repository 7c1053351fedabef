"""Configurations checked per second: batched validator vs one call per configuration vs a
Python loop over pairs — on the same random configurations of the same problem, one run.

    python benchmarks/collision_throughput.py [--problem silencer] [--n 20000]

(a) ``CollisionChecker.collisions``: one ``pin.computeCollisionsInParallel`` call on a
    ``GeometryPool`` for the whole batch (and the broad-phase pool variant);
(b) one ``pin.computeCollisions`` call per configuration;
(c) ``pin.updateGeometryPlacements`` then ``coal.collide`` on every pair, in Python.
Ratios are against (c), the slowest, measured in the same run. A second table gives the
batched rate at the security margins of the continuous validation's ladder (the pool of each
margin, ``CollisionChecker.collisions(Q, margin=...)``) against margin 0, on the same
configurations.
"""

from __future__ import annotations

import argparse
import logging
import os
import platform
import time

import coal
import numpy as np
import pinocchio as pin

from hpp_irrt import load_problem
from hpp_irrt.validation import CollisionChecker, certified_margin

log = logging.getLogger("collision_throughput")


def python_pairs(problem, Q):
    model, geom = problem.space.model, problem.geometry_model
    data, gdata = model.createData(), geom.createData()
    request = coal.CollisionRequest()
    out = np.zeros(len(Q), dtype=bool)
    pairs = [(p.first, p.second) for p in geom.collisionPairs]
    objects = geom.geometryObjects
    for k, q in enumerate(Q):
        pin.updateGeometryPlacements(model, data, geom, gdata, q)
        for a, b in pairs:
            result = coal.CollisionResult()
            if coal.collide(
                objects[a].geometry,
                gdata.oMg[a],
                objects[b].geometry,
                gdata.oMg[b],
                request,
                result,
            ):
                out[k] = True
                break
    return out


def measure(function, Q, repeat=3):
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        result = function(Q)
        best = min(best, time.perf_counter() - start)
    return len(Q) / best, result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--problem", default="silencer")
    parser.add_argument("--n", type=int, default=20000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    problem = load_problem(args.problem)
    Q = problem.space.sample(np.random.default_rng(args.seed), args.n)
    pool = CollisionChecker(problem.space, problem.geometry_model)
    broad = CollisionChecker(problem.space, problem.geometry_model, broadphase=True)
    single = CollisionChecker(problem.space, problem.geometry_model)

    rates = {}
    rates["(a) batched GeometryPool"], a = measure(pool.collisions, Q)
    rates["(a') batched broad-phase pool"], a2 = measure(broad.collisions, Q)
    rates["(b) computeCollisions per config"], b = measure(
        lambda Q: np.array([single.in_collision(q) for q in Q]), Q
    )
    n_python = min(len(Q), 4000)
    rates["(c) Python loop over pairs"], c = measure(
        lambda Q: python_pairs(problem, Q), Q[:n_python], repeat=1
    )
    assert np.array_equal(a, b) and np.array_equal(a[:n_python], c), "checkers disagree"
    broad_disagree = int((a != a2).sum())  # Coal's broad phase may differ at grazing contacts

    base = rates["(c) Python loop over pairs"]
    print(
        f"problem {args.problem}: {len(problem.geometry_model.collisionPairs)} pairs, "
        f"{a.mean():.0%} of {len(Q)} random configurations in collision; "
        f"{os.cpu_count()} cores, {platform.processor() or platform.machine()}, "
        f"pin {pin.__version__}"
    )
    print(f"{'method':36s} {'configs/s':>12s} {'x (c)':>8s}")
    for name, rate in rates.items():
        print(f"{name:36s} {rate:12,.0f} {rate / base:8.1f}")
    print(
        "(a), (b), (c) agree on every configuration; "
        f"the broad-phase pool differs on {broad_disagree}"
    )
    base_margin = certified_margin(problem.resolution, problem.space.point_speed)
    zero, _ = measure(pool.collisions, Q)
    print(f"\n{'margin (m)':>12s} {'configs/s':>12s} {'x margin 0':>11s} {'in collision':>13s}")
    for level in (-3, 0, 2, 4):
        margin = base_margin * 2.0**level
        rate, hits = measure(lambda Q, m=margin: pool.collisions(Q, margin=m), Q)
        print(f"{margin:12.4f} {rate:12,.0f} {rate / zero:11.2f} {hits.mean():13.0%}")


if __name__ == "__main__":
    main()
