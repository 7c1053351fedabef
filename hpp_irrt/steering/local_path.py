"""Local paths: what a steering method returns between two configurations (HPP's ``Path``).

A :class:`LocalPaths` object holds ``K`` local paths of one kind, so that planners steer,
cut and validate a whole round of edges in a few vectorised calls. Local path ``k`` goes
from ``Q0[k]`` (parameter ``t = 0``) to ``Q1[k]`` (``t = length[k]``); ``length`` is the
path's own measure in metres (the natural metric's arc length for straight paths, a
walking cost for Bézier curves). What every kind provides:

- ``eval(edge, t)`` and ``derivative(edge, t)``: configurations and ``dq/dt`` (tangent
  vectors) at parameters ``t`` of the local paths ``edge`` — both arrays of one length;
- ``speed_bound()``: for each local path, a bound ``v`` (m per unit of ``t``) on the speed of
  *every point of the robot* along it — what certified validation needs: over a parameter
  interval of length ``δ`` no point of the robot moves more than ``v·δ``;
- ``extract(t0, t1)``: the sub-paths, of the same kind (so that a shortcut of a Bézier path
  stays a Bézier path); ``t0 > t1`` gives the reversed piece;
- ``reversed()``, ``take(idx)``, ``concatenate(parts)``;
- ``params``: the numbers that, with the end points, rebuild each local path
  (``SteeringMethod.paths``) — none for straight paths, the inner control points for Bézier
  curves — so that trees store edges as arrays.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import ClassVar

import numpy as np

from ..spaces.configuration_space import ConfigurationSpace


class LocalPaths(ABC):
    """``K`` local paths of one kind (see the module docstring)."""

    kind: ClassVar[str] = "local"
    #: number of parameters stored per local path (``params.shape[1]``)
    n_params: ClassVar[int] = 0

    def __init__(
        self, space: ConfigurationSpace, Q0: np.ndarray, Q1: np.ndarray, length: np.ndarray
    ) -> None:
        self.space = space
        self.Q0, self.Q1 = np.atleast_2d(Q0), np.atleast_2d(Q1)
        self.length = np.asarray(length, dtype=float).reshape(-1)

    def __len__(self) -> int:
        return len(self.length)

    @property
    def params(self) -> np.ndarray:
        """Parameters rebuilding each local path with its end points, shape (K, n_params)."""
        return np.zeros((len(self), 0))

    @abstractmethod
    def eval(self, edge: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Configurations at parameters ``t`` of local paths ``edge``, shape (M, nq);
        ``t`` is clipped to each path's ``[0, length]``."""

    @abstractmethod
    def derivative(self, edge: np.ndarray, t: np.ndarray) -> np.ndarray:
        """``dq/dt`` at parameters ``t`` of local paths ``edge``, shape (M, nv)."""

    @abstractmethod
    def speed_bound(self) -> np.ndarray:
        """Bound on the speed of any robot point per unit of parameter, shape (K,)."""

    @abstractmethod
    def extract(self, t0: np.ndarray, t1: np.ndarray) -> LocalPaths:
        """Sub-path ``[t0[k], t1[k]]`` of each local path (reversed where ``t0 > t1``)."""

    @abstractmethod
    def take(self, idx: np.ndarray) -> LocalPaths:
        """The local paths ``idx`` (an index array or a boolean mask)."""

    @abstractmethod
    def reversed(self) -> LocalPaths:
        """Each local path run backwards: the same configurations, in reverse order."""

    @classmethod
    @abstractmethod
    def concatenate(cls, parts: list[LocalPaths]) -> LocalPaths:
        """One object holding the local paths of ``parts`` in order."""

    def end(self) -> np.ndarray:
        """``Q1``: the end configurations."""
        return self.Q1

    def _clip(self, edge: np.ndarray, t: np.ndarray) -> np.ndarray:
        # np.clip's result by np.minimum / np.maximum: a third of its cost on a round's rows
        return np.minimum(np.maximum(np.asarray(t, dtype=float), 0.0), self.length[edge])

    def _fraction(self, edge: np.ndarray, t: np.ndarray) -> np.ndarray:
        """``t / length`` of paths ``edge``, ``t`` clipped to ``[0, length]`` (0 where a path
        does not move)."""
        length = self.length[edge]
        moves = length > 0
        return np.where(moves, self._clip(edge, t) / np.where(moves, length, 1.0), 0.0)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({len(self)} local paths)"
