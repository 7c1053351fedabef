"""Paths: a sequence of waypoints joined by geodesics of the configuration space.

A :class:`Path` is parameterised by arc length ``s ∈ [0, length]`` in metric units (m).
It follows HPP's ``Path`` interface — ``eval(s)``, ``derivative(s)``, ``extract(s0, s1)``
— and is what every planner returns. Time parameterisation is the business of
:mod:`hpp_irrt.locomotion.trajectory` (TOPPRA).
"""

from __future__ import annotations

import numpy as np

from ..spaces.configuration_space import ConfigurationSpace


class Path:
    """Waypoints ``(N, nq)`` joined by geodesics, parameterised by arc length."""

    def __init__(self, space: ConfigurationSpace, waypoints: np.ndarray) -> None:
        waypoints = np.atleast_2d(np.asarray(waypoints, dtype=float))
        if waypoints.shape[1] != space.nq or len(waypoints) == 0:
            raise ValueError(
                f"waypoints must have shape (N >= 1, {space.nq}), got {waypoints.shape}"
            )
        self.space = space
        self.waypoints = waypoints
        self._tangents = space.differences(waypoints[:-1], waypoints[1:])
        self.segment_lengths = space.weighted_norms(self._tangents)
        self.cumulative = np.concatenate([[0.0], np.cumsum(self.segment_lengths)])

    @property
    def length(self) -> float:
        return float(self.cumulative[-1])

    def __len__(self) -> int:
        return len(self.waypoints)

    def _locate(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        s = np.clip(np.asarray(s, dtype=float), 0.0, self.length)
        k = np.clip(np.searchsorted(self.cumulative, s, side="right") - 1, 0, max(len(self) - 2, 0))
        if len(self) == 1:
            return k, np.zeros_like(s)
        lengths = self.segment_lengths[k]
        u = np.where(
            lengths > 0, (s - self.cumulative[k]) / np.where(lengths > 0, lengths, 1.0), 0.0
        )
        return k, np.clip(u, 0.0, 1.0)

    def eval_many(self, s: np.ndarray) -> np.ndarray:
        """Configurations at arc lengths ``s`` (shape (M, nq))."""
        s = np.atleast_1d(s)
        if len(self) == 1:
            return np.repeat(self.waypoints, len(s), axis=0)
        k, u = self._locate(s)
        return self.space.integrates(self.waypoints[k], u[:, None] * self._tangents[k])

    def eval(self, s: float) -> np.ndarray:
        """Configuration at arc length ``s`` (clipped to ``[0, length]``)."""
        return self.eval_many(np.array([s]))[0]

    def derivative(self, s: float) -> np.ndarray:
        """``dq/ds`` at ``s``: a tangent vector of unit weighted norm (zero on a point path)."""
        if len(self) == 1:
            return np.zeros(self.space.nv)
        k, _ = self._locate(np.array([s]))
        length = self.segment_lengths[k[0]]
        return self._tangents[k[0]] / length if length > 0 else np.zeros(self.space.nv)

    def extract(self, s0: float, s1: float) -> Path:
        """The part between arc lengths ``s0 <= s1``."""
        s0, s1 = sorted((float(np.clip(s0, 0, self.length)), float(np.clip(s1, 0, self.length))))
        inner = np.flatnonzero((self.cumulative > s0) & (self.cumulative < s1))
        points = [self.eval(s0), *self.waypoints[inner], self.eval(s1)]
        return Path(self.space, np.array(points))

    def reversed(self) -> Path:
        return Path(self.space, self.waypoints[::-1].copy())

    def sample(self, step: float) -> np.ndarray:
        """Configurations every at most ``step`` of arc length, waypoints included."""
        chunks = [self.waypoints[:1]]
        for k, length in enumerate(self.segment_lengths):
            n = max(1, int(np.ceil(length / step)))
            u = np.arange(1, n + 1) / n
            chunks.append(
                self.space.integrates(
                    np.repeat(self.waypoints[k : k + 1], n, 0), u[:, None] * self._tangents[k]
                )
            )
        return np.concatenate(chunks)

    def __repr__(self) -> str:
        return f"Path({len(self)} waypoints, length {self.length:.3f})"
