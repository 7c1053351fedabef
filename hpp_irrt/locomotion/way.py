"""The way from the character to the goal: a taut 2-D polyline kept and repaired across
iterations of the interactive planner.

The goal-less IRRT (:class:`~hpp_irrt.planners.target_irrt.TargetIRRT`) finds *a* path in
its tree, which zigzags and, once the tree has been re-rooted many times, may start by
going back along old branches. What the character walks must be short and stable from one
iteration to the next (a way that changes at every iteration makes it wander), so the
interactive loop keeps a :class:`Way`:

- **pulled taut** when it comes from the tree: from each vertex, the farthest vertex joined
  by a valid straight segment of the position problem is the next one, found by galloping
  (vertices 1, 2, 4, 8… ahead) then bisection — a few validations per corner, whatever the
  length of the tree path;
- **repaired** at the next iterations instead of planned again: the character's new
  position is joined to the farthest of the next few vertices it sees, and a goal that
  moved by at most ``repair_distance`` is joined to the last vertices (the last one dropped
  when the one before sees the goal). Only when a repair fails does the loop ask the tree.
"""

from __future__ import annotations

import numpy as np

from ..problem import Problem


class Way:
    """A taut polyline in a position ``problem`` (see the module docstring).

    Args:
        problem: the position problem (straight local paths, its path validation).
        repair_distance: a goal that moved farther than this (m) is not repaired.
        lookahead: vertices ahead tried when joining a new start.
    """

    def __init__(self, problem: Problem, repair_distance: float = 1.0, lookahead: int = 3) -> None:
        self.problem = problem
        self.repair_distance = float(repair_distance)
        self.lookahead = int(lookahead)
        self.vertices: np.ndarray | None = None
        self.validated = 0

    def _valid(self, A: np.ndarray, B: np.ndarray) -> np.ndarray:
        """Whether each straight segment ``A[k] → B[k]`` is valid (one batched call)."""
        A, B = np.atleast_2d(A), np.atleast_2d(B)
        same = np.linalg.norm(B - A, axis=1) <= 1e-12
        ok = same.copy()
        if (~same).any():
            paths, joined = self.problem.steering.steer(A[~same], B[~same])
            ok[~same] = joined & self.problem.path_validation.validate(paths, "none").valid
            self.validated += int((~same).sum())
        return ok

    def _farthest(self, W: np.ndarray, i: int) -> int:
        """The farthest ``j > i`` with a valid segment ``W[i] → W[j]`` (galloping then
        bisection; ``W[i] → W[i + 1]`` is a tree edge, valid)."""
        last = len(W) - 1
        if last == i + 1 or self._valid(W[i], W[last])[0]:
            return last
        good, bad, step = i + 1, last, 1
        while good + step < bad:
            if self._valid(W[i], W[good + step])[0]:
                good, step = good + step, 2 * step
            else:
                bad = good + step
        while bad - good > 1:
            mid = (good + bad) // 2
            if self._valid(W[i], W[mid])[0]:
                good = mid
            else:
                bad = mid
        return good

    def taut(self, W: np.ndarray) -> np.ndarray:
        """``W`` pulled taut: from each vertex, the farthest one it sees is the next."""
        W = np.asarray(W, dtype=float)
        keep = [0]
        while keep[-1] < len(W) - 1:
            keep.append(self._farthest(W, keep[-1]))
        return W[keep]

    def set(self, polyline: np.ndarray) -> np.ndarray:
        """Take a new way from ``polyline`` (a tree path), pulled taut."""
        self.vertices = self.taut(polyline)
        return self.vertices

    def clear(self) -> None:
        self.vertices = None

    def repair(self, start: np.ndarray, goal: np.ndarray) -> np.ndarray | None:
        """The way from ``start`` to ``goal`` by repairing the kept one, or ``None`` (no way
        kept, the goal moved too far, or a new end is not visible)."""
        V = self.vertices
        if V is None or np.linalg.norm(goal - V[-1]) > self.repair_distance:
            return None
        start, goal = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
        rest = V[1:]  # the vertices ahead, the old goal last
        # the start: the goal if it sees it, else the farthest of the next few vertices
        ahead = np.vstack([rest[: self.lookahead], goal[None]])
        ok = self._valid(np.repeat(start[None], len(ahead), 0), ahead)
        if ok[-1]:
            self.vertices = np.vstack([start, goal])
            return self.vertices
        if not ok[:-1].any():
            return None
        inner = rest[int(np.flatnonzero(ok[:-1])[-1]) :]
        if np.linalg.norm(inner[-1] - goal) <= 1e-9:
            inner = inner[:-1]
        # the goal: from the vertex before the last if it sees it, else from the last
        if len(inner) >= 2 and self._valid(inner[-2], goal)[0]:
            inner = inner[:-1]
        elif len(inner) and not self._valid(inner[-1], goal)[0]:
            return None
        self.vertices = np.vstack([start, inner, goal]) if len(inner) else np.vstack([start, goal])
        return self.vertices
