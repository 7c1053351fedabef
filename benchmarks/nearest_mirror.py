"""Nearest-neighbour queries with and without the quaternions' mirror images in large blocks.

:class:`~hpp_irrt.spaces.nearest.NearestNeighbours` stores a block of up to
``mirrored_blocks`` nodes with both signs of each quaternion, and a larger block with one
point per node, searched for the queries' mirrors last where they may still improve. The
baseline stores every block with both signs (``mirrored_blocks`` = inf, the index before
this change). Both answer batches of 32 uniform queries (RRT's round) over the same
random-walk tree (each node a step of ``--step`` from a random earlier one), interleaved
batch by batch in one process, CPU time; the answers must be identical.

    python benchmarks/nearest_mirror.py [--problem hole] [--nodes 1000,20000,100000]
        [--batches 200] [--step 0.1] [--seed 0]

Prints, per tree size, the blocks, the time per batch of each and the ratio (default ÷
baseline; < 1: faster).
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from hpp_irrt import load_problem
from hpp_irrt.spaces.nearest import NearestNeighbours


def random_walk_tree(space, start: np.ndarray, n: int, step: float, rng) -> np.ndarray:
    """``n`` nodes, each a Gaussian step from a random earlier one (resampled out of bounds)."""
    nodes = np.empty((n, space.nq))
    nodes[0] = start
    for i in range(1, n, 1000):
        m = min(1000, n - i)
        moved = space.integrates(
            nodes[rng.integers(0, i, m)], step * rng.normal(size=(m, space.nv))
        )
        inside = space.within_bounds(moved)
        nodes[i : i + m] = np.where(inside[:, None], moved, space.sample(rng, m))
    return nodes


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--problem", default="hole")
    parser.add_argument("--nodes", default="1000,20000,100000")
    parser.add_argument("--batches", type=int, default=200)
    parser.add_argument("--step", type=float, default=0.1)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    problem = load_problem(args.problem)
    space, distance = problem.space, problem.space.metric
    print(f"{args.problem}: {args.batches} batches of 32 queries, interleaved, CPU time")
    print(f"{'nodes':>8} {'blocks (mirrored: *)':<34} {'baseline ms':>12} {'ms':>8} {'ratio':>7}")
    for n in (int(x) for x in args.nodes.split(",")):
        rng = np.random.default_rng(args.seed)
        nodes = random_walk_tree(space, problem.q_start, n, args.step, rng)
        Q = space.sample(rng, 32 * args.batches)
        base = NearestNeighbours(distance, mirrored_blocks=sys.maxsize)
        ours = NearestNeighbours(distance)
        spent = [0.0, 0.0]
        for b in range(args.batches):
            q = Q[32 * b : 32 * b + 32]
            answers = []
            for j, index in enumerate((base, ours)):
                t = time.process_time()
                answers.append(index.nearest(q, nodes))
                spent[j] += time.process_time() - t
            if not all(np.array_equal(x, y) for x, y in zip(*answers, strict=True)):
                print(f"different answers at {n} nodes, batch {b}", file=sys.stderr)
                return 1
        blocks = " ".join(f"{blk.size}{'*' if blk.mirrored else ''}" for blk in ours._blocks)
        a, c = (1e3 * s / args.batches for s in spent)
        print(f"{n:>8} {blocks:<34} {a:>12.3f} {c:>8.3f} {c / a:>7.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
