"""Calibrate the difficulty of a problem: our planners on a few seeds, one run at a time.

``python scenes/tools/calibrate.py slot --planners rrt,rrtconnect --seeds 0:5 --time-limit 60
[--margin 0]`` prints one line per run (solved, planning time, iterations, nodes) and the
success count and median time per planner. Runs are sequential, in this process, with the
problem's checker using one thread (the machine is shared: run one calibration at a time).
``--margin`` overrides the security margin (0: margin-free, as continuous validation).
``--paths DIR`` writes each solved path's waypoints to ``DIR/PLANNER_sSEED.npy`` (a start for
``scenes/tools/references.py --waypoints``).
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

import numpy as np

from hpp_irrt import load_problem, make_planner


def seeds(text: str) -> list[int]:
    """``A:B`` (A..B-1) or a comma list."""
    if ":" in text:
        a, b = text.split(":")
        return list(range(int(a), int(b)))
    return [int(s) for s in text.split(",")]


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("problem")
    parser.add_argument("--planners", default="rrt,rrtconnect")
    parser.add_argument("--seeds", default="0:3")
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--margin", type=float, default=None)
    parser.add_argument("--paths", type=Path, default=None, help="save solved paths here")
    args = parser.parse_args(argv)
    options = {} if args.margin is None else {"security_margin": args.margin}
    problem = load_problem(args.problem, **options)
    problem.checker.threads = 1
    out = sys.stdout
    out.write(f"{problem.name}: security margin {problem.security_margin:g}\n")
    for name in args.planners.split(","):
        times = []
        runs = seeds(args.seeds)
        for seed in runs:
            planner = make_planner(name, problem, seed)
            solution = planner.solve(time_limit=args.time_limit)
            stats = solution.stats
            out.write(
                f"  {name} seed {seed}: solved {solution.solved} time {stats.time:.2f} s "
                f"iterations {stats.iterations} nodes {stats.nodes}\n"
            )
            out.flush()
            if solution.solved:
                times.append(stats.time)
                if args.paths is not None:
                    args.paths.mkdir(parents=True, exist_ok=True)
                    np.save(args.paths / f"{name}_s{seed}.npy", solution.path.waypoints)
        median = f"{statistics.median(times):.2f} s" if times else "-"
        out.write(f"  {name}: solved {len(times)}/{len(runs)}, median time {median}\n")


if __name__ == "__main__":
    main()
