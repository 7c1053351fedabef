"""Paths: a sequence of local paths, parameterised by the sum of their lengths.

A :class:`Path` is what every planner returns and every optimizer takes (HPP's
``PathVector``): local paths of one kind (:mod:`.local_path`) end to end, parameter
``s ∈ [0, length]`` in metres. It follows HPP's ``Path`` interface — ``eval(s)``,
``derivative(s)``, ``extract(s0, s1)`` — and knows its space and how its waypoints are
joined (``kind``: ``"straight"`` geodesics or ``"bezier"`` curves), so that a record of it
can be re-checked anywhere. Time parameterisation is the business of
:mod:`hpp_irrt.locomotion.trajectory` (TOPPRA).
"""

from __future__ import annotations

import numpy as np

from ..spaces.configuration_space import ConfigurationSpace
from .local_path import LocalPaths
from .straight import StraightPaths


class Path:
    """Local paths end to end (or a single configuration).

    Args:
        space: the configuration space.
        waypoints: ``(N, nq)`` configurations joined by straight local paths — the short
            form; ignored when ``local_paths`` is given.
        local_paths: the local paths, ``local_paths.Q0[k + 1] == local_paths.Q1[k]``.
    """

    def __init__(
        self,
        space: ConfigurationSpace,
        waypoints: np.ndarray | None = None,
        *,
        local_paths: LocalPaths | None = None,
    ) -> None:
        self.space = space
        if local_paths is None:
            waypoints = np.atleast_2d(np.asarray(waypoints, dtype=float))
            if waypoints.ndim != 2 or waypoints.shape[1] != space.nq or len(waypoints) == 0:
                raise ValueError(
                    f"waypoints must have shape (N >= 1, {space.nq}), got {waypoints.shape}"
                )
            if len(waypoints) == 1:
                self._point = waypoints[0].copy()
                self.local_paths = None
            else:
                self.local_paths = StraightPaths(space, waypoints[:-1], waypoints[1:])
                self._point = None
        else:
            if len(local_paths) == 0:
                raise ValueError("a path needs at least one local path")
            self.local_paths, self._point = local_paths, None
        lengths = np.zeros(0) if self.local_paths is None else self.local_paths.length
        self.segment_lengths = lengths
        self.cumulative = np.concatenate([[0.0], np.cumsum(lengths)])

    # -- what it is -------------------------------------------------------------------------
    @property
    def kind(self) -> str:
        """How waypoints are joined: the kind of its local paths."""
        return "straight" if self.local_paths is None else self.local_paths.kind

    @property
    def waypoints(self) -> np.ndarray:
        """The ends of the local paths, shape (N, nq)."""
        if self.local_paths is None:
            return self._point[None, :]
        return np.concatenate([self.local_paths.Q0, self.local_paths.Q1[-1:]])

    @property
    def length(self) -> float:
        return float(self.cumulative[-1])

    def __len__(self) -> int:
        """Number of waypoints."""
        return 1 if self.local_paths is None else len(self.local_paths) + 1

    # -- evaluation -------------------------------------------------------------------------
    def _locate(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        s = np.clip(np.asarray(s, dtype=float), 0.0, self.length)
        n = len(self.segment_lengths)
        k = np.clip(np.searchsorted(self.cumulative, s, side="right") - 1, 0, n - 1)
        return k, s - self.cumulative[k]

    def _check(self, s: np.ndarray) -> np.ndarray:
        s = np.atleast_1d(np.asarray(s, dtype=float))
        if not np.all(np.isfinite(s)):
            raise ValueError(f"path parameter must be finite, got {s[~np.isfinite(s)][:3]}")
        return s

    def eval_many(self, s: np.ndarray) -> np.ndarray:
        """Configurations at parameters ``s`` (clipped to ``[0, length]``), shape (M, nq)."""
        s = self._check(s)
        if self.local_paths is None:
            return np.repeat(self._point[None, :], len(s), axis=0)
        k, t = self._locate(s)
        return self.local_paths.eval(k, t)

    def eval(self, s: float) -> np.ndarray:
        """Configuration at parameter ``s`` (clipped to ``[0, length]``)."""
        return self.eval_many(np.array([s]))[0]

    def derivatives(self, s: np.ndarray) -> np.ndarray:
        """``dq/ds`` at parameters ``s`` (tangent vectors; zero on a point path)."""
        s = self._check(s)
        if self.local_paths is None:
            return np.zeros((len(s), self.space.nv))
        k, t = self._locate(s)
        return self.local_paths.derivative(k, t)

    def derivative(self, s: float) -> np.ndarray:
        """``dq/ds`` at ``s``: a tangent vector (unit natural-metric norm on straight paths)."""
        return self.derivatives(np.array([s]))[0]

    # -- pieces -----------------------------------------------------------------------------
    def extract(self, s0: float, s1: float) -> Path:
        """The part between parameters ``s0`` and ``s1`` (reversed if ``s0 > s1``)."""
        s0, s1 = (float(v) for v in self._check([s0, s1]))
        if s0 > s1:
            return self.extract(s1, s0).reversed()
        s0, s1 = np.clip([s0, s1], 0.0, self.length)
        if self.local_paths is None or s1 - s0 <= 0.0:
            return Path(self.space, self.eval(s0)[None, :])
        (k0, k1), (t0, t1) = self._locate(np.array([s0, s1]))
        if t1 <= 0.0 and k1 > k0:  # s1 at the start of segment k1: end at the previous one
            k1, t1 = k1 - 1, self.segment_lengths[k1 - 1]
        if k0 == k1:
            piece = self.local_paths.take(np.array([k0])).extract(np.array([t0]), np.array([t1]))
            return Path(self.space, local_paths=piece)
        first = self.local_paths.take(np.array([k0])).extract(
            np.array([t0]), self.segment_lengths[k0 : k0 + 1]
        )
        last = self.local_paths.take(np.array([k1])).extract(np.zeros(1), np.array([t1]))
        parts = [first, self.local_paths.take(np.arange(k0 + 1, k1)), last]
        parts = [p for p in parts if len(p)]
        return Path(self.space, local_paths=type(first).concatenate(parts))

    def reversed(self) -> Path:
        if self.local_paths is None:
            return Path(self.space, self._point[None, :])
        return Path(
            self.space,
            local_paths=self.local_paths.reversed().take(np.arange(len(self.local_paths))[::-1]),
        )

    @classmethod
    def concatenate(cls, paths: list[Path]) -> Path:
        """Paths end to end (each must start where the previous one ends)."""
        parts = [p.local_paths for p in paths if p.local_paths is not None]
        if not parts:
            return paths[0]
        return Path(paths[0].space, local_paths=type(parts[0]).concatenate(parts))

    def sample(self, step: float) -> np.ndarray:
        """Configurations every at most ``step`` of parameter, waypoints included."""
        if self.local_paths is None:
            return self._point[None, :].copy()
        n = np.maximum(1, np.ceil(self.segment_lengths / step).astype(np.int64))
        edge = np.repeat(np.arange(len(n)), n)
        starts = np.cumsum(n) - n
        j = np.arange(edge.size) - np.repeat(starts, n) + 1
        t = j / n[edge] * self.segment_lengths[edge]
        return np.concatenate([self.waypoints[:1], self.local_paths.eval(edge, t)])

    def __repr__(self) -> str:
        return f"Path({len(self)} waypoints, {self.kind}, length {self.length:.3f})"
