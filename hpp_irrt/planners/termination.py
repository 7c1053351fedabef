"""Termination conditions of a planner's ``solve`` (OMPL's ``PlannerTerminationCondition``).

Conditions compose with ``|``: ``TimeLimit(5) | IterationLimit(10_000) | external``.
``solve`` also stops as soon as a solution is found unless told otherwise.
"""

from __future__ import annotations

import threading
import time
from abc import ABC, abstractmethod
from typing import TYPE_CHECKING

from ..errors import PlanningError

if TYPE_CHECKING:
    from .base import Planner


class TerminationCondition(ABC):
    """Decides, between two planner steps, whether ``solve`` must stop."""

    def start(self) -> None:  # noqa: B027 - optional hook
        """Called once when ``solve`` starts (clocks start here)."""

    @abstractmethod
    def __call__(self, planner: Planner) -> bool: ...

    def reason(self) -> str:
        return type(self).__name__

    def __or__(self, other: TerminationCondition) -> AnyOf:
        return AnyOf(self, other)


class AnyOf(TerminationCondition):
    """Stops when any of its conditions does; ``reason()`` names the one that did."""

    def __init__(self, *conditions: TerminationCondition) -> None:
        self.conditions = [
            c
            for cond in conditions
            for c in (cond.conditions if isinstance(cond, AnyOf) else [cond])
        ]
        self._fired: TerminationCondition | None = None

    def start(self) -> None:
        for c in self.conditions:
            c.start()

    def __call__(self, planner):
        for c in self.conditions:
            if c(planner):
                self._fired = c
                return True
        return False

    def reason(self) -> str:
        return self._fired.reason() if self._fired else "AnyOf"


class TimeLimit(TerminationCondition):
    """Wall-clock limit in seconds (> 0)."""

    def __init__(self, seconds: float) -> None:
        if not seconds > 0:
            raise PlanningError(f"time limit must be > 0 seconds, got {seconds}")
        self.seconds = float(seconds)
        self._deadline = float("inf")

    def start(self) -> None:
        self._deadline = time.perf_counter() + self.seconds

    def __call__(self, planner) -> bool:
        return time.perf_counter() >= self._deadline

    def reason(self) -> str:
        return f"time limit {self.seconds:g} s"


class IterationLimit(TerminationCondition):
    """Limit on the planner's iteration count (samples drawn)."""

    def __init__(self, iterations: int) -> None:
        if iterations <= 0:
            raise PlanningError(f"iteration limit must be > 0, got {iterations}")
        self.iterations = int(iterations)

    def __call__(self, planner) -> bool:
        return planner.stats.iterations >= self.iterations

    def reason(self) -> str:
        return f"iteration limit {self.iterations}"


class ExternalStop(TerminationCondition):
    """Stops when :meth:`stop` is called, from any thread (a GUI button, Ctrl-C, a device)."""

    def __init__(self) -> None:
        self.event = threading.Event()

    def stop(self) -> None:
        self.event.set()

    def __call__(self, planner) -> bool:
        return self.event.is_set()

    def reason(self) -> str:
        return "stopped"
