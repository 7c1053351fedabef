"""Latency of one iteration of the interactive locomotion planner as the walk gets longer.

    python benchmarks/interactive_locomotion_latency.py [--distances 10 50 100 200]
        [--window 100] [--baseline-repeats 3] [--seed 0]

A simulated user moves the target round the apartment (a seeded tour of free stops, room to
room, short holds) and the character follows it on the virtual clock, until it has walked
the largest distance asked. For each distance ``D``: the wall time (and the thread's CPU
time) of the ``window`` iterations after the walk passes ``D`` metres — p50, p95, max —
and, in the same run, the cost of one iteration of a **regenerate-everything** baseline at
that point (the paper's Algorithm 3 as written: PATH_TO_TRAJ of the whole root path walked
so far, then ANIMATE of all of it, as every iteration does there) — median of
``baseline-repeats``. Printed: the table, the baseline's growth beside ours, and the two
targets of issue 10: p95 ≤ 30 ms at 100 m, and p95 at 200 m ≤ 1.2 × p95 at 10 m.

The machine is shared: wall times include waiting for a core; CPU times do not.
"""

from __future__ import annotations

import argparse
import logging
import time

import numpy as np

from hpp_irrt.devices.target_user import TargetUser, TourOptions
from hpp_irrt.locomotion import HumanModel, LocomotionController, load_or_build
from hpp_irrt.locomotion import path_to_trajectory as to_trajectory
from hpp_irrt.locomotion.interactive import InteractiveLocomotion
from hpp_irrt.locomotion.position_space import position_problem
from hpp_irrt.locomotion.semi_interactive import walking_problem

log = logging.getLogger("interactive_locomotion_latency")


def baseline_iteration(session: InteractiveLocomotion, controller: LocomotionController) -> float:
    """Seconds of one regenerate-everything iteration: the whole walked root path (the
    played root, one waypoint every 5 cm of motion of a point 0.5 m from the root) timed,
    and all of it animated."""
    root = session.root
    step = np.linalg.norm(np.diff(root[:, :2], axis=0), axis=1)
    step += 0.5 * np.abs(np.diff(root[:, 2]))
    keep = np.flatnonzero(np.diff(np.floor(np.concatenate([[0.0], np.cumsum(step)]) / 0.05)))
    path = root[np.unique(np.concatenate([[0], keep, [len(root) - 1]]))]
    start = time.perf_counter()
    trajectory = to_trajectory(path, session.limits, session.options.animate.trajectory)
    controller.animate(trajectory)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--distances", type=float, nargs="+", default=[10, 50, 100, 200])
    parser.add_argument("--window", type=int, default=100, help="iterations measured per point")
    parser.add_argument("--baseline-repeats", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    logging.basicConfig(level=logging.WARNING)
    logging.getLogger("toppra").setLevel(logging.ERROR)

    problem = walking_problem("apartment")
    position = position_problem(problem)
    human = HumanModel()
    library = load_or_build(human=human)
    controller = LocomotionController(library, human)
    tour = TourOptions(stops=400, min_hop=3.0, obstacle_share=0.1, hold=(0.3, 1.0), speed=1.0)
    user = TargetUser.tour(position, seed=args.seed, options=tour)
    session = InteractiveLocomotion(problem, user, seed=args.seed, library=library, human=human)

    distances = sorted(args.distances)
    rows = []
    wall0 = time.perf_counter()
    chunk = 5.0  # session seconds per run() call
    for target in distances:
        while session.distance < target:
            session.run(session.time + chunk, settle=False)
        first = len(session.iterations)
        while len(session.iterations) < first + args.window:
            session.run(session.time + chunk, settle=False)
        window = session.iterations[first : first + args.window]
        wall = np.array([r.latency for r in window]) * 1e3
        cpu = np.array([r.cpu for r in window]) * 1e3
        base = [baseline_iteration(session, controller) for _ in range(args.baseline_repeats)]
        rows.append((target, session.distance, wall, cpu, 1e3 * float(np.median(base))))
        print(
            f"  {target:5.0f} m passed at {session.time:6.1f} s of session "
            f"({time.perf_counter() - wall0:5.0f} s of wall time)",
            flush=True,
        )

    print()
    print(
        "walked (m)  ours: p50   p95   max wall (ms) | p50   p95 cpu (ms) | baseline (ms) "
        "| baseline / ours p50"
    )
    for target, walked, wall, cpu, base in rows:
        print(
            f"{target:6.0f} ({walked:5.1f})   {np.percentile(wall, 50):6.1f} "
            f"{np.percentile(wall, 95):6.1f} {wall.max():6.1f}       | "
            f"{np.percentile(cpu, 50):5.1f} {np.percentile(cpu, 95):5.1f}       | "
            f"{base:10.1f}    | {base / np.percentile(wall, 50):8.1f}x"
        )
    first, last = rows[0], rows[-1]
    growth_ours = np.percentile(last[2], 95) / np.percentile(first[2], 95)
    growth_cpu = np.percentile(last[3], 95) / np.percentile(first[3], 95)
    growth_base = last[4] / first[4]
    print()
    print(
        f"growth from {first[0]:.0f} m to {last[0]:.0f} m: ours p95 x{growth_ours:.2f} "
        f"(cpu x{growth_cpu:.2f}), baseline x{growth_base:.1f}"
    )
    at100 = [r for r in rows if r[0] == 100]
    if at100:
        p95 = np.percentile(at100[0][2], 95)
        print(f"target p95 <= 30 ms at 100 m: {p95:.1f} ms -> {'met' if p95 <= 30 else 'NOT met'}")
    print(
        f"target p95(200 m) <= 1.2 x p95(10 m): x{growth_ours:.2f} -> "
        f"{'met' if growth_ours <= 1.2 else 'NOT met'}"
    )


if __name__ == "__main__":
    main()
