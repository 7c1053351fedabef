"""How long a simulated user takes to follow a problem's guide, with and without the scale.

    python benchmarks/guide_following.py [PROBLEM_OR_FILE ...]

For each problem (default: the shipped ones with a guide) and each dexterity: the problem's
interaction scale (:mod:`hpp_irrt.scale`), the guide's metric length, and the time the
simulated user takes to follow it (``SimulatedUser.duration``, a deterministic figure: no
timing involved) with the problem's scale and with a scale of 1 — the former absolute speeds
of 0.08 / 0.15 / 0.25 m/s, whatever the problem's units. A copy of a problem ×100 should give
the same "scaled" times as the original.
"""

from __future__ import annotations

import argparse
import logging

from hpp_irrt import load_problem, make_device
from hpp_irrt.cli.common import out
from hpp_irrt.devices import DEXTERITIES

DEFAULT = ("hole", "silencer", "apartment", "apartment_2d")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("problems", nargs="*", default=DEFAULT, help="names or TOML files")
    args = parser.parse_args()
    logging.basicConfig(level=logging.WARNING)
    out(
        f"{'problem':<16} {'scale':>8} {'guide':>9}  "
        + "  ".join(f"{level + ' scaled / fixed':>24}" for level in DEXTERITIES)
    )
    for name in args.problems:
        problem = load_problem(name)
        space = problem.space
        user = make_device("simulated", problem, "medium")
        W = user.waypoints
        length = sum(space.distance(W[i], W[i + 1]) for i in range(len(W) - 1))
        cells = []
        for level in DEXTERITIES:
            scaled = make_device("simulated", problem, level).duration
            fixed = make_device("simulated", problem, level, problem_scale=1.0).duration
            cells.append(f"{scaled:>9.1f} s / {fixed:>9.1f} s")
        out(f"{problem.name:<16} {problem.scale:>8.3f} {length:>9.2f}  " + "  ".join(cells))


if __name__ == "__main__":
    main()
