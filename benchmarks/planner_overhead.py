"""Planner overhead: where our RRT's time goes, and its collision throughput against OMPL's.

On each problem (default ``hole`` and ``silencer``), measured in the same run:

- our RRT: collision checks per second, and the share of its wall time spent inside
  Pinocchio/Coal calls (the batched ``computeCollisionsInParallel`` calls of its validator);
  the validator's own limit on that workload (checks ÷ time inside those calls), and our
  RRT's throughput as a fraction of it (= that share);
- OMPL's RRT on the same problem (``hpp_irrt.bench.peers.ompl_peer``: SE(3) state space, a
  validity checker calling ``pinocchio.computeCollisions`` on the same models with the same
  security margin, the same resolution and range): checks per second and its share inside
  ``computeCollisions``;
- the ratio of the two throughputs.

Each planner runs ``--seeds`` times until solved or ``--time-limit``; throughputs are total
checks ÷ total planning time. One collision thread (``--threads``) for ours, as OMPL's single
thread. Our validator checks all of a step's edges together, 1 sample per edge in the first
batched call, then 2, 4, … up to 32: an edge whose first collision is at its k-th sample
costs at most 2k − 1 checks (OMPL, which stops at the first invalid state, pays k) — compare
iterations per second too.

    python benchmarks/planner_overhead.py [--problems hole,silencer] [--seeds 5]
        [--time-limit 10] [--threads 1]
"""

from __future__ import annotations

import argparse
import os
import sys
import time

from hpp_irrt.problem import load_problem
from hpp_irrt.run import make_planner


def measure_ours(problem, seeds: int, time_limit: float) -> dict:
    checks = seconds = elapsed = iterations = 0.0
    solved = 0
    for seed in range(seeds):
        planner = make_planner("rrt", problem, seed)
        solution = planner.solve(time_limit=time_limit)
        st = solution.stats
        checks += st.collision_checks
        seconds += st.collision_seconds
        elapsed += st.time
        iterations += st.iterations
        solved += solution.solved
    return {
        "checks_per_second": checks / elapsed,
        "share_in_collision": seconds / elapsed,
        "validator_limit": checks / seconds if seconds else float("nan"),
        "iterations_per_second": iterations / elapsed,
        "solved": solved,
        "time": elapsed,
    }


def measure_ompl(problem, seeds: int, time_limit: float) -> dict:
    from hpp_irrt.bench.peers import ompl_peer

    checks = seconds = elapsed = nodes = 0.0
    solved = 0
    for _ in range(seeds):  # one process, seeded once: successive runs draw new samples
        run = ompl_peer.OmplProblem(problem, timed_checker=True).solve("RRT", time_limit)
        checks += run.collision_checks
        seconds += run.collision_seconds
        elapsed += run.time
        nodes += run.nodes
        solved += run.solved
    return {
        "checks_per_second": checks / elapsed,
        "share_in_collision": seconds / elapsed,
        "nodes_per_second": nodes / elapsed,
        "solved": solved,
        "time": elapsed,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--problems", default="hole,silencer")
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--time-limit", type=float, default=10.0)
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args(argv)

    try:
        from hpp_irrt.bench.peers import ompl_peer

        ompl_ok, reason = ompl_peer.available()
    except ImportError as exc:  # pragma: no cover
        ompl_ok, reason = False, str(exc)
    if ompl_ok:
        ompl_peer.seed_ompl(0)
    else:
        print(f"OMPL not measured: {reason} (pip install 'hpp-irrt[bench]')")
    print(
        f"{args.seeds} runs per planner, each until solved or {args.time_limit:g} s; "
        f"{args.threads} collision thread(s) for ours; {os.cpu_count()} cores"
    )
    header = (
        f"{'problem':10} {'our RRT checks/s':>17} {'in Pin/Coal':>12} {'validator limit':>16} "
        f"{'ours/limit':>10} {'OMPL RRT checks/s':>18} {'OMPL in Pin':>12} {'ours/OMPL':>10}"
    )
    print(header)
    rows = []
    for name in args.problems.split(","):
        problem = load_problem(name)
        problem.checker.threads = max(1, min(args.threads, problem.checker.n_threads))
        t0 = time.perf_counter()
        ours = measure_ours(problem, args.seeds, args.time_limit)
        ompl = measure_ompl(problem, args.seeds, args.time_limit) if ompl_ok else None
        ratio = ours["checks_per_second"] / ompl["checks_per_second"] if ompl else float("nan")
        print(
            f"{name:10} {ours['checks_per_second']:>15,.0f}/s {ours['share_in_collision']:>11.0%} "
            f"{ours['validator_limit']:>14,.0f}/s {ours['share_in_collision']:>9.0%}  "
            + (
                f"{ompl['checks_per_second']:>16,.0f}/s {ompl['share_in_collision']:>11.0%} "
                f"{ratio:>9.2f}×"
                if ompl
                else f"{'-':>18} {'-':>12} {'-':>10}"
            )
        )
        rows.append((name, ours, ompl, time.perf_counter() - t0))
    print()
    for name, ours, ompl, spent in rows:
        line = (
            f"{name}: our RRT solved {ours['solved']}/{args.seeds} in {ours['time']:.1f} s, "
            f"{ours['iterations_per_second']:,.0f} iterations/s"
        )
        if ompl:
            line += (
                f"; OMPL RRT solved {ompl['solved']}/{args.seeds} in {ompl['time']:.1f} s, "
                f"{ompl['nodes_per_second']:,.0f} tree nodes/s"
            )
        print(line + f" ({spent:.0f} s)")
    sys.stdout.flush()
    return 0


if __name__ == "__main__":
    code = main()
    os._exit(code)  # OMPL's bindings report reference leaks at interpreter exit: skip it
