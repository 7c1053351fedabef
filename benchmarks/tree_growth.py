"""Cost of a planner iteration as the tree grows: iterations per second by tree size.

RRT on a problem it cannot solve quickly (default: ``hole`` with a 0.22 m hole for a
0.2 m cube, goal bias 0 so that the tree keeps growing), one run to ``--nodes`` nodes; the
rate is measured over windows of iterations and reported at 1 k, 10 k, 20 k, 50 k and 100 k
nodes, each as a ratio to the rate at 1 k nodes measured in the same run (issue target:
>= 0.6 at 100 k). The share of time in nearest-neighbour queries and in collision checks
is printed beside it. Rates are per second of the process's CPU time (``time.process_time``:
other processes' load on a shared machine changes between the 1 k and the 100 k marks of
one run, which skews wall-clock ratios); the wall-clock rate and ratio are printed too.

Even CPU time drifts on a shared VM (the host's other guests take the caches and the
clock): six runs of the same code gave 0.28–0.80 at 100 k on 2026-12-17. So the tree and the
generator state are also copied at each mark, and after the growth the marks are measured
again *interleaved*: ``--passes`` passes, each running ``--steps`` steps from every mark's
copy in turn (the same work each pass). The second table gives, per mark, the median
rate over the passes and the median of the per-pass ratios to the 1 k mark, measured
seconds apart.

    python benchmarks/tree_growth.py [--problem hole] [--param hole_size=0.22]
        [--nodes 100000] [--seed 0] [--passes 7] [--steps 40]
"""

from __future__ import annotations

import argparse
import copy
import statistics
import sys
import time

from hpp_irrt import RRT, RRTOptions, load_problem
from hpp_irrt.planners.tree import Tree

MARKS = (1_000, 10_000, 20_000, 50_000, 100_000)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--problem", default="hole")
    parser.add_argument("--param", default="hole_size=0.22")
    parser.add_argument("--nodes", type=int, default=100_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--passes", type=int, default=7, help="interleaved passes (0: none)")
    parser.add_argument("--steps", type=int, default=40, help="steps per mark and pass")
    args = parser.parse_args(argv)
    key, _, value = args.param.partition("=")
    problem = load_problem(args.problem, {key: float(value)} if key else None)
    planner = RRT(problem, RRTOptions(goal_bias=0.0, try_direct=False), seed=args.seed)
    nn_seconds = [0.0]
    nearest = Tree.nearest_many

    def timed(self, Q):
        start = time.process_time()
        try:
            return nearest(self, Q)
        finally:
            nn_seconds[0] += time.process_time() - start

    Tree.nearest_many = timed
    planner.start_solve()
    marks = [m for m in MARKS if m <= args.nodes]
    rows, window, snapshots = [], [], []
    checker = problem.checker.stats
    while marks and len(planner.trees[0]) < args.nodes:
        t0, w0, it0, nn0, c0 = (
            time.process_time(),
            time.perf_counter(),
            planner.stats.iterations,
            nn_seconds[0],
            checker.seconds,
        )
        planner.step()
        window.append(
            (
                time.process_time() - t0,
                planner.stats.iterations - it0,
                nn_seconds[0] - nn0,
                checker.seconds - c0,
                time.perf_counter() - w0,
            )
        )
        if len(planner.trees[0]) >= marks[0]:
            snapshots.append(
                (
                    marks[0],
                    copy.deepcopy(planner.trees[0]),
                    copy.deepcopy(planner.rng.bit_generator.state),
                )
            )
            recent = window[-200:]
            seconds = sum(w[0] for w in recent)
            wall = sum(w[4] for w in recent)
            rows.append(
                (
                    marks.pop(0),
                    sum(w[1] for w in recent) / seconds,
                    sum(w[2] for w in recent) / seconds,
                    sum(w[3] for w in recent) / wall,  # the checker times wall-clock
                    sum(w[1] for w in recent) / wall,
                )
            )
            window.clear()
    interleaved = _interleaved(planner, snapshots, args.passes, args.steps, nn_seconds)
    Tree.nearest_many = nearest
    base = rows[0][1]
    print(f"{args.problem} {args.param}: RRT, seed {args.seed}, rates over the last <= 200 steps")
    print(
        f"{'nodes':>8} {'iterations/s':>13} {'ratio to 1k':>12} {'NN share':>9}"
        f" {'collision share':>16} {'wall it/s':>10} {'wall ratio':>11}"
    )
    for nodes, rate, nn, coll, wall in rows:
        print(
            f"{nodes:>8} {rate:>13.0f} {rate / base:>12.2f} {nn:>9.0%} {coll:>16.0%}"
            f" {wall:>10.0f} {wall / rows[0][4]:>11.2f}"
        )
    if interleaved:
        print(
            f"interleaved: {args.passes} passes of {args.steps} steps from each mark's copy "
            "(CPU time)"
        )
        print(
            f"{'nodes':>8} {'iterations/s':>13} {'min-max':>13} {'ratio to 1k':>12} {'NN share':>9}"
        )
        for mark, rates, ratios, nn in interleaved:
            print(
                f"{mark:>8} {statistics.median(rates):>13.0f} "
                f"{f'{min(rates):.0f}-{max(rates):.0f}':>13} "
                f"{statistics.median(ratios):>12.2f} {nn:>9.0%}"
            )
    return 0


def _interleaved(planner, snapshots, passes: int, steps: int, nn_seconds: list[float]):
    """Rates at each mark measured again, the marks in turn within each pass: per mark, the
    rates of the passes, their ratios to the first mark's rate of the same pass, and the
    nearest-neighbour share."""
    if passes <= 0 or not snapshots:
        return []
    rates = {mark: [] for mark, _, _ in snapshots}
    nn = {mark: 0.0 for mark, _, _ in snapshots}
    cpu = {mark: 0.0 for mark, _, _ in snapshots}
    for _ in range(passes):
        for mark, tree, state in snapshots:
            planner.trees[0] = copy.deepcopy(tree)
            planner.rng.bit_generator.state = copy.deepcopy(state)
            it0, nn0, t0 = planner.stats.iterations, nn_seconds[0], time.process_time()
            for _ in range(steps):
                planner.step()
            seconds = time.process_time() - t0
            rates[mark].append((planner.stats.iterations - it0) / seconds)
            nn[mark] += nn_seconds[0] - nn0
            cpu[mark] += seconds
    first = snapshots[0][0]
    return [
        (
            mark,
            rates[mark],
            [r / b for r, b in zip(rates[mark], rates[first], strict=True)],
            nn[mark] / cpu[mark],
        )
        for mark, _, _ in snapshots
    ]


if __name__ == "__main__":
    sys.exit(main())
