"""Locomotion quality: how the character walks through the apartment, per planning variant.

    python benchmarks/locomotion_quality.py [--seeds 20] [--time-limit 30] [--rounds 100]
                                           [--threads N]

For every variant and seed: plan, PATH_TO_TRAJ (the planned path followed exactly, validated
corner blends), ANIMATE, then measure (``hpp_irrt.locomotion.metrics``): planning time,
trajectory duration, share of the walk done backwards or sideways, maximum curvature,
heading reversals, stops, the clearance of the animated ``human`` model's own meshes to the
furniture (minimum distance, frames in contact), and whether the walked root is collision
free under a margin-free check every centimetre of root motion. Printed side by side:
median [min–max] over the seeds (counts: total).

Variants (same flat, start and goal):

* ``box, planned θ``: ``apartment`` (character box, planar root x, y, θ), RRT-Connect +
  RandomShortcut with straight steering; the character keeps the planned heading, which is
  what the box was validated at — the walk goes sideways and backwards where the random θ
  says so.
* ``cylinder, tangent θ``: ``apartment_2d`` (cylinder, translation2d root), RRT-Connect +
  RandomShortcut; the heading is the walking direction, with turns in place at corners.
* ``box, Bézier + forward``: the box with the walking parts of the semi-interactive planner
  (:func:`hpp_irrt.locomotion.semi_interactive.walking_problem`: curvature-bounded Bézier
  steering whose heading is the tangent, forward-favouring distance), RRT (RRT-Connect's
  exact joins between two Bézier trees are rarely feasible) then RandomShortcut, which keeps
  the Bézier pieces; the walk follows the curves and their headings exactly.
"""

from __future__ import annotations

import argparse
import logging
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from hpp_irrt import RRT, CollisionChecker, Path, RandomShortcut, RRTConnect, load_problem
from hpp_irrt.locomotion import HumanModel, LocomotionController, animate, load_or_build
from hpp_irrt.locomotion import path_to_trajectory as to_trajectory
from hpp_irrt.locomotion.metrics import human_clearance, walk_quality
from hpp_irrt.locomotion.root_path import samples_by_displacement
from hpp_irrt.locomotion.semi_interactive import walking_problem
from hpp_irrt.optimizers import RandomShortcutOptions

log = logging.getLogger("locomotion_quality")


@dataclass(frozen=True)
class Settings:
    time_limit: float
    rounds: int


def plan_straight(problem, seed: int, settings: Settings) -> Path | None:
    """Today's planner: RRT-Connect (straight steering) then RandomShortcut."""
    solution = RRTConnect(problem, seed=seed).solve(time_limit=settings.time_limit)
    if not solution.solved:
        return None
    options = RandomShortcutOptions(rounds=settings.rounds)
    return RandomShortcut(problem, options, seed=seed).optimize(solution.path)


def plan_bezier_forward(problem, seed: int, settings: Settings) -> Path | None:
    """The box with Bézier steering and the forward-favouring distance: RRT then a shortcut
    that keeps Bézier pieces (issue 9, items 2–4)."""
    solution = RRT(problem, seed=seed).solve(time_limit=settings.time_limit)
    if not solution.solved:
        return None
    options = RandomShortcutOptions(rounds=settings.rounds)
    return RandomShortcut(problem, options, seed=seed).optimize(solution.path)


@dataclass(frozen=True)
class Variant:
    name: str
    problem: Callable[[], object]
    plan: Callable[..., Path | None]


VARIANTS = (
    Variant("box, planned θ", lambda: load_problem("apartment"), plan_straight),
    Variant("cylinder, tangent θ", lambda: load_problem("apartment_2d"), plan_straight),
    Variant("box, Bézier + forward", lambda: walking_problem("apartment"), plan_bezier_forward),
)


def root_collides(problem, trajectory) -> bool:
    """Margin-free check of the walked root every centimetre of robot-point motion."""
    rotating = problem.space.nq == 4
    radius = problem.radius if rotating else 0.0
    times, poses = samples_by_displacement(trajectory, trajectory.duration, 0.01, radius)
    q = trajectory.configurations(times) if rotating else poses[:, :2]
    free = CollisionChecker(problem.space, problem.geometry_model, 0.0)
    return bool(free.collisions(q).any())


def measure(variant: Variant, problem, controller, seed: int, settings: Settings) -> dict:
    start = time.perf_counter()
    path = variant.plan(problem, seed, settings)
    planning = time.perf_counter() - start
    if path is None:
        return {"solved": 0}
    trajectory = to_trajectory(path, controller.library.limits, problem=problem)
    animation = animate(trajectory, controller=controller)
    quality = walk_quality(trajectory)
    clearance = human_clearance(animation, problem.scene.collision_objects, controller.human)
    return {
        "solved": 1,
        "planning time (s)": planning,
        "duration (s)": quality.duration,
        "distance (m)": quality.distance,
        "backwards or sideways (%)": 100 * quality.backward_or_sideways_share,
        "backwards (%)": 100 * quality.backward_share,
        "max curvature (1/m)": quality.max_curvature,
        "heading reversals": quality.heading_reversals,
        "stops": quality.stops,
        "human min clearance (mm)": 1000 * clearance.min_distance,
        "human frames in contact": clearance.frames_in_contact,
        "human frames": clearance.frames,
        "root collides (runs)": int(root_collides(problem, trajectory)),
    }


COUNTS = ("solved", "root collides (runs)")


def cell(values: list[float], key: str) -> str:
    if key in COUNTS:
        return f"{int(sum(values))}"
    if not values:
        return "–"
    v = np.asarray(values, dtype=float)
    digits = 0 if key.endswith("(mm)") or "frames" in key or key in ("stops",) else 2
    med, lo, hi = (f"{x:.{digits}f}" for x in (np.median(v), v.min(), v.max()))
    return f"{med} [{lo}–{hi}]"


def print_table(rows: dict[str, list[dict]], seeds: int, missing: dict[str, str]) -> None:
    keys = ["solved"]
    for runs in rows.values():
        for run in runs:
            keys += [k for k in run if k not in keys]
    names = list(rows) + list(missing)
    table = [["", *names]]
    for key in keys:
        line = [key]
        for name in names:
            if name in missing:
                line.append(missing[name] if key == "solved" else "")
                continue
            values = [run[key] for run in rows[name] if key in run]
            line.append(cell(values, key) + (f" / {seeds}" if key == "solved" else ""))
        table.append(line)
    widths = [max(len(r[i]) for r in table) for i in range(len(names) + 1)]
    for k, line in enumerate(table):
        print(" | ".join(c.ljust(w) for c, w in zip(line, widths, strict=True)))
        if k == 0:
            print("-+-".join("-" * w for w in widths))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--time-limit", type=float, default=30.0, help="planning, seconds")
    parser.add_argument("--rounds", type=int, default=100, help="RandomShortcut rounds")
    parser.add_argument(
        "--threads",
        type=int,
        help="collision threads (default: all cores; 1 is faster on a loaded machine)",
    )
    args = parser.parse_args()
    logging.basicConfig(level=logging.WARNING)
    settings = Settings(args.time_limit, args.rounds)
    human = HumanModel()
    controller = LocomotionController(load_or_build(human=human), human)
    rows: dict[str, list[dict]] = {}
    missing: dict[str, str] = {}
    for variant in VARIANTS:
        problem = variant.problem()
        if args.threads:
            problem.checker.threads = args.threads
        runs = []
        for seed in range(args.seeds):
            try:
                runs.append(measure(variant, problem, controller, seed, settings))
            except NotImplementedError as exc:
                missing[variant.name] = f"not built yet ({exc})"
                break
        if variant.name not in missing:
            rows[variant.name] = runs
    print(
        f"apartment, {args.seeds} seeds, time limit {args.time_limit:g} s, shortcut rounds "
        f"{args.rounds}, collision threads {args.threads or 'all'}: median [min–max] over the "
        "solved seeds\n"
    )
    print_table(rows, args.seeds, missing)


if __name__ == "__main__":
    main()
