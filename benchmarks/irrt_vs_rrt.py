"""IRRT with simulated users (novice / medium / expert) against RRT and RRT-Connect.

    python benchmarks/irrt_vs_rrt.py [--seeds 5] [--time-limit 60] [--holes 0.30,0.28,0.26]

Same problems, same collision checker, same time limit, in one run: for each problem
(``silencer`` and ``hole`` at each clearance) and planner, the success rate and the median
time to solution (unsolved runs counted at the limit), then the ratio of each median to
IRRT (medium)'s. Runs are sequential (one planner at a time on the machine).
"""

from __future__ import annotations

import argparse
import logging
import platform
import time

import numpy as np

from hpp_irrt import InteractiveSession, load_problem, make_device
from hpp_irrt.run import make_planner

log = logging.getLogger("irrt_vs_rrt")

USERS = ("novice", "medium", "expert")


def run_once(problem, planner: str, seed: int, time_limit: float) -> tuple[bool, float]:
    if planner.startswith("irrt:"):
        device = make_device("simulated", problem, planner.split(":")[1], seed=seed)
        result = InteractiveSession(problem, device, seed=seed).run(
            time_limit=time_limit, shortcut=False
        )
        solution = result.solution
    else:
        solution = make_planner(planner, problem, seed).solve(time_limit=time_limit)
    return solution.solved, solution.stats.time if solution.solved else time_limit


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--holes", default="0.30,0.28,0.26", help="hole_size values")
    parser.add_argument("--no-silencer", action="store_true")
    args = parser.parse_args()
    logging.basicConfig(level=logging.WARNING)
    planners = [f"irrt:{u}" for u in USERS] + ["rrt", "rrtconnect"]
    problems = [] if args.no_silencer else [("silencer", {})]
    problems += [(f"hole {h}", {"hole_size": float(h)}) for h in args.holes.split(",") if h]
    print(
        f"{platform.processor() or platform.machine()}, {args.seeds} seeds, "
        f"time limit {args.time_limit:g} s"
    )
    for label, params in problems:
        problem = load_problem(label.split()[0], params or None)
        rows = {}
        for planner in planners:
            results = [
                run_once(problem, planner, seed, args.time_limit) for seed in range(args.seeds)
            ]
            solved = np.array([r[0] for r in results])
            times = np.array([r[1] for r in results])
            rows[planner] = (solved.mean(), float(np.median(times)))
            log.info("%s %s: %s", label, planner, results)
        reference = rows["irrt:medium"][1]
        print(f"\n{label}")
        print(f"  {'planner':14s} {'success':>8s} {'median s':>9s} {'÷ IRRT medium':>14s}")
        for planner, (rate, median) in rows.items():
            print(f"  {planner:14s} {rate:8.0%} {median:9.2f} {median / reference:14.1f}")
    print(f"\n(unsolved runs count at the limit; finished {time.strftime('%Y-%m-%d %H:%M')})")


if __name__ == "__main__":
    main()
