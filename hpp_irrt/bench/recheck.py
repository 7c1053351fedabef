"""Independent re-check of a returned path with hpp-irrt's checker: dense, no margin.

Every planner's final path (ours, OMPL's, HPP's) is sampled every ``resolution / finer`` of
the metric (HPP's: at its own ``Path.eval`` samples, as dense) and checked with a
:class:`~hpp_irrt.validation.CollisionChecker` with **no** security margin. Planners that
validate edges only at discrete samples can return paths that graze obstacles between
them; the verdict says so, with the deepest penetration found (Coal's signed distance).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ..problem import Problem, load_problem
from ..steering.path import Path
from ..validation.collision import CollisionChecker

#: Re-check resolution: this many times finer than the problem's.
FINER = 10

COLLISION_FREE = "collision free"
COLLIDES = "collides"
NOT_RECHECKED = "-"
BAD_ENDS = "wrong end points"


@dataclass
class Verdict:
    """The re-check of one path."""

    verdict: str  # COLLISION_FREE, COLLIDES, BAD_ENDS or NOT_RECHECKED (no path)
    samples: int = 0
    colliding_samples: int = 0
    #: deepest penetration (m, > 0) among colliding samples, 0 if none
    depth: float = 0.0
    #: arc length (metric) of the first colliding sample, if any
    first_collision: float | None = None


@functools.lru_cache(maxsize=16)
def _problem(name: str, parameters: tuple) -> tuple[Problem, CollisionChecker]:
    problem = load_problem(name, dict(parameters) or None)
    return problem, CollisionChecker(problem.space, problem.geometry_model, security_margin=0.0)


def recheck(
    name: str,
    parameters: tuple,
    waypoints: np.ndarray | None,
    dense: np.ndarray | None = None,
    finer: int = FINER,
) -> Verdict:
    """Re-check a path given by its waypoints (our straight lines between them) or by its
    own dense samples ``dense``; the path must join the problem's start and goal."""
    if waypoints is None or len(waypoints) == 0:
        return Verdict(NOT_RECHECKED)
    problem, checker = _problem(name, parameters)
    space = problem.space
    waypoints = np.asarray(waypoints, dtype=float)
    tolerance = 1e-6 + problem.resolution * 1e-3
    if (
        space.distance(waypoints[0], problem.q_start) > tolerance
        or space.distance(waypoints[-1], problem.q_goal) > tolerance
    ):
        return Verdict(BAD_ENDS)
    if dense is not None:
        Q = np.asarray(dense, dtype=float)
        steps = space.weighted_norms(space.differences(Q[:-1], Q[1:])) if len(Q) > 1 else []
        arc = np.cumsum(np.r_[0.0, steps])
    else:
        path = Path(space, waypoints)
        step = problem.resolution / finer
        Q = path.sample(step)
        arc = _arc_lengths(path, step)
    hits = checker.collisions(Q) | ~space.within_bounds(Q)
    if not hits.any():
        return Verdict(COLLISION_FREE, len(Q))
    colliding = np.flatnonzero(hits)
    depth = 0.0
    for i in colliding[:: max(1, len(colliding) // 50)]:  # ≤ ~50 distance queries
        depth = max(depth, -checker.clearance(Q[i]).distance)
    return Verdict(COLLIDES, len(Q), int(hits.sum()), float(depth), float(arc[colliding[0]]))


def _arc_lengths(path: Path, step: float) -> np.ndarray:
    """Arc length of each sample of ``path.sample(step)`` (same layout)."""
    out = [np.zeros(1)]
    for k, length in enumerate(path.segment_lengths):
        n = max(1, int(np.ceil(length / step)))
        out.append(path.cumulative[k] + length * np.arange(1, n + 1) / n)
    return np.concatenate(out)
