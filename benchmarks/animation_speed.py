"""Animation speed: seconds of walking animation generated per second of compute.

A slalom root path (heading along the tangent, with side steps and a turn on the spot in
the middle) is sized so that its TOPPRA trajectory lasts about ``--duration`` seconds
(default 60). The script prints the TOPPRA time, the controller (ANIMATE) time and the
ratio animation duration / compute time (target: ≥ 50× real time), then the stance-foot
slip of every stance phase on straight, turning and side-stepping walks.

    python benchmarks/animation_speed.py [--duration 60] [--fps 30] [--html walk.html]

The gait library is loaded from the cache (built first if needed; its build time is
printed separately and not counted).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from hpp_irrt.locomotion import (
    HumanModel,
    LocomotionController,
    animate,
    load_or_build,
    path_to_trajectory,
    stance_slip,
)
from hpp_irrt.locomotion.controller import ControllerOptions


def slalom(length: float, n: int = 400) -> np.ndarray:
    """(x, y, θ) waypoints: a slalom of amplitude 1.5 m and wavelength 8 m, then side steps
    and a half turn on the spot, then the slalom back."""
    s = np.linspace(0.0, length, n)
    x, y = s, 1.5 * np.sin(2 * np.pi * s / 8.0)
    th = np.unwrap(np.arctan2(np.gradient(y), np.gradient(x)))
    out = np.column_stack([x, y, th])
    end = out[-1].copy()
    side = np.array(
        [end + [-np.sin(end[2]) * d, np.cos(end[2]) * d, 0.0] for d in np.linspace(0, 1.5, 16)[1:]]
    )
    turn = np.array([side[-1] + [0.0, 0.0, a] for a in np.linspace(0, np.pi, 16)[1:]])
    back = out[::-1].copy()
    back[:, 1] += side[-1, 1] - end[1]
    back[:, 0] += side[-1, 0] - end[0]
    back[:, 2] = back[:, 2] + np.pi + (turn[-1, 2] - np.pi - back[0, 2])
    return np.vstack([out, side, turn, back[1:]])


def reference_walks() -> dict[str, np.ndarray]:
    u = np.linspace(0.0, 1.0, 40)
    a = np.linspace(0.0, np.pi, 60)
    return {
        "straight (6 m)": np.column_stack([6.0 * u, 0 * u, 0 * u]),
        "turning (half circle, r = 2 m)": np.column_stack([2 * np.sin(a), 2 - 2 * np.cos(a), a]),
        "side-stepping (1.5 m left)": np.column_stack([0 * u, 1.5 * u, 0 * u]),
        "turning on the spot (π)": np.column_stack([0 * u, 0 * u, np.pi * u]),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=60.0, help="target walk duration (s)")
    parser.add_argument("--fps", type=float, default=30.0)
    parser.add_argument("--html", help="also write the replay of the long walk to this file")
    args = parser.parse_args()

    human = HumanModel()
    t0 = time.perf_counter()
    library = load_or_build(human=human)
    elapsed = time.perf_counter() - t0
    print(f"gait library: {len(library.samples)} samples, loaded/built in {elapsed:.2f} s")
    controller = LocomotionController(library, human, ControllerOptions(fps=args.fps))

    length = 30.0
    for _ in range(3):  # size the slalom so that the walk lasts about --duration seconds
        traj = path_to_trajectory(slalom(length), library.limits)
        length *= args.duration / traj.duration
    path = slalom(length)
    n_rep = 5
    toppra_times, anim_times = [], []
    for _ in range(n_rep):
        t0 = time.perf_counter()
        traj = path_to_trajectory(path, library.limits)
        toppra_times.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        anim = controller.animate(traj)
        anim_times.append(time.perf_counter() - t0)
    t_toppra, t_anim = float(np.median(toppra_times)), float(np.median(anim_times))
    print(f"walk: {2 * length:.1f} m of slalom, side steps, half turn: {traj.duration:.1f} s")
    print(f"  TOPPRA (PATH_TO_TRAJ): {1e3 * t_toppra:.1f} ms (median of {n_rep})")
    ratio, ratio_all = anim.duration / t_anim, anim.duration / (t_anim + t_toppra)
    print(
        f"  ANIMATE: {anim.frames} frames ({anim.duration:.1f} s at {args.fps:g} fps) in "
        f"{t_anim:.3f} s -> {ratio:.0f}x real time ({ratio_all:.0f}x with TOPPRA)"
    )
    slips = stance_slip(human, anim.configurations, anim.contacts)
    print(f"  stance slip: max {1e3 * max(s.slip for s in slips):.3f} mm over {len(slips)} stances")
    if args.html:
        t0 = time.perf_counter()
        anim.save_html(args.html)
        print(f"  HTML replay {args.html} written in {time.perf_counter() - t0:.1f} s")

    print("stance-foot slip per stance phase (mm):")
    for name, p in reference_walks().items():
        a = animate(p, controller=controller)
        s = np.array([x.slip for x in stance_slip(human, a.configurations, a.contacts)]) * 1e3
        print(f"  {name:32s} {len(s):3d} stances  max {s.max():.3f}  mean {s.mean():.3f}")


if __name__ == "__main__":
    main()
