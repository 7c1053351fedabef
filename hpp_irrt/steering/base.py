"""The steering-method interface (HPP's ``SteeringMethod``) and its reversal.

A steering method joins configurations by local paths (:mod:`.local_path`); planners,
path optimizers and the path validation only use this interface, so a curved local method
(:mod:`.bezier`) plugs in where the straight one (:mod:`.straight`) is today.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any

import numpy as np

from ..spaces.configuration_space import ConfigurationSpace
from .errors import SteeringError
from .local_path import LocalPaths


class SteeringMethod(ABC):
    """Makes local paths between configurations (HPP's ``SteeringMethod``).

    ``steer`` may refuse pairs it cannot join (a Bézier curve beyond its curvature bound):
    it returns the local paths and a mask of the pairs joined; refused pairs hold a
    placeholder that must not be used.
    """

    kind: str = "steering"
    #: parameters per local path stored by trees (``LocalPaths.n_params``)
    n_params: int = 0
    #: whether :meth:`toward` may end away from the sample's own configuration
    free_headings: bool = False

    def __init__(self, space: ConfigurationSpace) -> None:
        self.space = space

    @abstractmethod
    def steer(self, Q0: np.ndarray, Q1: np.ndarray) -> tuple[LocalPaths, np.ndarray]:
        """Local paths ``Q0[k] → Q1[k]`` and whether each pair could be joined."""

    @abstractmethod
    def paths(self, Q0: np.ndarray, Q1: np.ndarray, params: np.ndarray) -> LocalPaths:
        """Rebuild stored local paths from their end points and ``params``."""

    def toward(self, Q0: np.ndarray, Q1: np.ndarray) -> tuple[LocalPaths, np.ndarray, np.ndarray]:
        """Local paths *heading for* ``Q1`` — what a tree extends along toward samples.

        Returns ``(paths, joined, exact)``: where ``exact``, the path ends at ``Q1``; elsewhere
        a method may end it at another configuration of ``Q1``'s position (a Bézier curve
        arriving along its chord when the sample's own heading is beyond the curvature
        bound). The default is :meth:`steer`, exact everywhere.
        """
        paths, joined = self.steer(Q0, Q1)
        return paths, joined, joined.copy()

    def away(self, Q0: np.ndarray, Q1: np.ndarray) -> tuple[LocalPaths, np.ndarray, np.ndarray]:
        """Like :meth:`toward` with the free heading at the start: local paths from ``Q0``'s
        position (its own heading where possible) to ``Q1`` exactly."""
        paths, joined = self.steer(Q0, Q1)
        return paths, joined, joined.copy()

    def steer_one(self, q0: np.ndarray, q1: np.ndarray) -> LocalPaths | None:
        """The local path ``q0 → q1``, or ``None`` if this method cannot join them."""
        paths, ok = self.steer(np.asarray(q0)[None, :], np.asarray(q1)[None, :])
        return paths if ok[0] else None

    def join(self, q0: np.ndarray, q1: np.ndarray) -> LocalPaths:
        """The local path ``q0 → q1``; :class:`SteeringError` saying why if there is none."""
        path = self.steer_one(q0, q1)
        if path is None:
            raise SteeringError(
                f"{self.kind} steering cannot join {np.round(q0, 6).tolist()} to "
                f"{np.round(q1, 6).tolist()}: {self.why_not(np.asarray(q0), np.asarray(q1))}"
            )
        return path

    def why_not(self, q0: np.ndarray, q1: np.ndarray) -> str:
        """Why ``q0 → q1`` cannot be joined (for error messages)."""
        return "no local path"

    def reversed(self) -> SteeringMethod:
        """Steering for a tree grown from the goal: ``steer(a, b)`` is the reverse of this
        method's ``b → a`` path, so that the solution runs forward along its curves."""
        return ReversedSteering(self)

    def describe(self) -> dict[str, Any]:
        """The spec that rebuilds this steering method (``make_steering``) — records keep it."""
        return {"kind": self.kind}


class ReversedSteering(SteeringMethod):
    """``steer(a, b) = base.steer(b, a).reversed()`` (see :meth:`SteeringMethod.reversed`)."""

    def __init__(self, base: SteeringMethod) -> None:
        super().__init__(base.space)
        self.base = base
        self.kind, self.n_params = base.kind, base.n_params
        self.free_headings = base.free_headings

    def steer(self, Q0, Q1):
        paths, ok = self.base.steer(Q1, Q0)
        return paths.reversed(), ok

    def toward(self, Q0, Q1):
        # a tree grown from the goal reaches a sample backwards along a forward path that
        # *leaves* the sample's position: the free heading is at the sample's end
        paths, ok, exact = self.base.away(Q1, Q0)
        return paths.reversed(), ok, exact

    def paths(self, Q0, Q1, params):
        return self.base.paths(Q0, Q1, params)

    def reversed(self) -> SteeringMethod:
        return self.base

    def describe(self) -> dict[str, Any]:
        return self.base.describe()
