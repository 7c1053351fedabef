"""Random shortcut: its cost against the planning, and the path it gives, by check budget
and by candidates per batched validation call.

    python benchmarks/shortcut_budget.py [--problems apartment,crate,doors,silencer,slot]
        [--planner rrtconnect] [--seeds 0:4] [--time-limit 10] [--shares 1,0.5,0.25]
        [--groups 4]

For each problem and seed the planner solves once; the same solution path is then shortened
with each ``RandomShortcutOptions.check_share`` (the shortcut stops once it has spent that
share of the planner's collision checks, at least ``min_checks``) at the default ``group``,
and with each of ``--groups`` (candidates validated per batched call) at the default share,
each from a fresh optimizer with the same seed. Printed per problem (medians over the solved
seeds): the shortcut's time ÷ the planning time (issue 11's target: ≤ 0.5) and the path
length ÷ the length given by the defaults, both measured in this run; the planner's path
length ÷ that length shows what the shortcut removed.
"""

from __future__ import annotations

import argparse
import logging
import statistics
import sys
import time

from hpp_irrt import RandomShortcut, RandomShortcutOptions, load_problem, make_planner
from hpp_irrt.bench.spec import parse_seeds


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--problems", default="apartment,crate,doors,silencer,slot")
    parser.add_argument("--planner", default="rrtconnect")
    parser.add_argument("--seeds", default="0:4")
    parser.add_argument("--time-limit", type=float, default=10.0)
    parser.add_argument("--shares", default="1,0.5,0.25", help="check_share values")
    parser.add_argument("--groups", default="4", help="group values (at the default share)")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.WARNING)
    defaults = RandomShortcutOptions()
    variants = [(defaults.check_share, defaults.group)]
    variants += [(float(s), defaults.group) for s in args.shares.split(",")]
    variants += [(defaults.check_share, int(g)) for g in args.groups.split(",") if g]
    variants = list(dict.fromkeys(variants))  # the defaults first, each variant once
    default = variants[0]
    print(
        f"{args.planner}, seeds {args.seeds}, time limit {args.time_limit:g} s; medians over "
        f"the solved seeds; lengths relative to check_share = {default[0]:g}, group = "
        f"{default[1]} (the defaults)"
    )
    names = [f"s{s:g} g{g}" for s, g in variants]
    print(
        f"{'problem':12s} {'solved':>6s} {'plan s':>7s}"
        + "".join(f" {'t÷plan ' + n:>14s} {'len ' + n:>12s}" for n in names)
        + f" {'planner len':>11s}"
    )
    for name in args.problems.split(","):
        problem = load_problem(name)
        rows = []
        for seed in parse_seeds(args.seeds):
            solution = make_planner(args.planner, problem, seed).solve(time_limit=args.time_limit)
            if not solution.solved:
                continue
            st = solution.stats
            out = {}
            for share, group in variants:
                options = RandomShortcutOptions(check_share=share, group=group)
                optimizer = RandomShortcut(problem, options, seed)
                t0 = time.perf_counter()
                path = optimizer.optimize(solution.path, st.collision_checks)
                out[share, group] = (time.perf_counter() - t0, path.length)
            base = out[default][1]
            rows.append(
                (
                    st.time,
                    {s: (t / st.time, length / base) for s, (t, length) in out.items()},
                    solution.path.length / base,
                )
            )
        if not rows:
            print(f"{name:12s} {0:>6d}")
            continue
        line = f"{name:12s} {len(rows):>6d} {statistics.median(r[0] for r in rows):>7.3g}"
        for v in variants:
            line += f" {statistics.median(r[1][v][0] for r in rows):>14.2f}"
            line += f" {statistics.median(r[1][v][1] for r in rows):>12.3f}"
        print(line + f" {statistics.median(r[2] for r in rows):>11.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
