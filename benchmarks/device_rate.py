"""Device-loop rate and p99 period while the planner runs, for each loop design.

    python benchmarks/device_rate.py [--seconds 5]

The same simulated user is polled at a 1 kHz target while IRRT plans on the silencer:
(1) the loop in its own process, sleeping to each deadline (the session's default for a
device without ``precise_timing``), (2) the same, spinning the last 0.3 ms of each period
(the default for haptic arms), (3) in a thread of the planner's process (what the GIL
allows), (4) in a thread with ``sys.setswitchinterval(2e-4)``. For each: the loop's rate and
periods, its own CPU share (cores: what it takes from the planner on a small machine), and
the planner's iteration rate as a ratio to design (1)'s. Target: ≥ 1 kHz, p99 period < 2 ms.
"""

from __future__ import annotations

import argparse
import logging
import sys

from hpp_irrt import DeviceLoopOptions, InteractiveSession, load_problem, make_device


def measure(
    problem, process: bool, seconds: float, switch: float | None = None, spin: bool | None = None
) -> dict:
    old = sys.getswitchinterval()
    if switch is not None:
        sys.setswitchinterval(switch)
    try:
        device = make_device("simulated", problem, "medium", seed=0)
        session = InteractiveSession(
            problem, device, seed=0, loop_options=DeviceLoopOptions(process=process, spin=spin)
        )
        result = session.run(time_limit=seconds, stop_on_solution=False, shortcut=False)
    finally:
        sys.setswitchinterval(old)
    stats = result.device_stats
    stats["planner_iterations_per_s"] = (
        result.solution.stats.iterations / result.solution.stats.time
    )
    return stats


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--problem", default="silencer")
    args = parser.parse_args()
    logging.basicConfig(level=logging.WARNING)
    problem = load_problem(args.problem)
    designs = {
        "process (default)": measure(problem, True, args.seconds),
        "process, spinning": measure(problem, True, args.seconds, spin=True),
        "thread": measure(problem, False, args.seconds),
        "thread, switchinterval 0.2 ms": measure(problem, False, args.seconds, 2e-4),
    }
    base = designs["process (default)"]["planner_iterations_per_s"]
    print(
        f"device loop at a 1 kHz target while IRRT plans on {args.problem} "
        f"({args.seconds:g} s each)"
    )
    print(
        f"{'design':32s} {'rate Hz':>8s} {'p50 ms':>7s} {'p99 ms':>7s} "
        f"{'loop CPU':>8s} {'planner it/s':>13s} {'÷ process':>9s}"
    )
    for name, s in designs.items():
        print(
            f"{name:32s} {s['loop_rate_hz']:8.0f} {s['period_p50_ms']:7.2f} "
            f"{s['period_p99_ms']:7.2f} {s['loop_cpu_share']:8.2f} "
            f"{s['planner_iterations_per_s']:13.0f} {s['planner_iterations_per_s'] / base:9.2f}"
        )


if __name__ == "__main__":
    main()
