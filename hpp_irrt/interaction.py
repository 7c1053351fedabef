"""What the user and the planner share: the user's state in, the planner's feedback out.

The paper's two loops share "only a few data": the user's configuration and the
pseudo-forces. :class:`UserState` is what the planner reads at each step;
:class:`Feedback` is what it writes back (``Fa`` for the device's force output and the
viewer's arrow). A :class:`UserSource` connects a planner to whoever provides them — a
live device loop (:mod:`hpp_irrt.session`), a replayed log, or nothing.

Every state the planner consumed is logged with the step that consumed it
(:class:`InteractionEvent`): replaying those events gives the same tree, exactly.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np


@dataclass
class UserState:
    """The user as the planner sees it at one step.

    Attributes:
        t: device time of the sample (s).
        q: the user's configuration.
        q_before: the user's configuration ``horizon`` seconds earlier (for ``Fu``).
        activity: 1 while the user moves, decaying to 0 when idle; 0 means the planner
            runs as plain RRT.
        connected: False once the device stopped sending or disconnected.
    """

    t: float
    q: np.ndarray
    q_before: np.ndarray
    activity: float
    connected: bool = True

    def to_dict(self) -> dict:
        return {
            "t": self.t,
            "q": np.asarray(self.q).tolist(),
            "q_before": np.asarray(self.q_before).tolist(),
            "activity": self.activity,
            "connected": self.connected,
        }

    @classmethod
    def from_dict(cls, data: dict) -> UserState:
        return cls(
            float(data["t"]),
            np.asarray(data["q"], dtype=float),
            np.asarray(data["q_before"], dtype=float),
            float(data["activity"]),
            bool(data["connected"]),
        )


@dataclass
class Feedback:
    """The planner's output to the user at one step (tangent vectors at ``q_user``)."""

    step: int
    q_user: np.ndarray
    com: np.ndarray
    fa: np.ndarray
    fu: np.ndarray
    fr: np.ndarray


@dataclass
class InteractionEvent:
    """A user state and the planner step that consumed it (for exact replay)."""

    step: int
    state: UserState


class UserSource(Protocol):
    """Where a planner gets the user's state and sends its feedback."""

    def user_state(self, step: int) -> UserState | None:
        """The state to use at planner step ``step`` (``None``: no user, plain RRT)."""

    def publish(self, feedback: Feedback) -> None:
        """Receive the planner's pseudo-forces after a step."""


class StaticUser:
    """A user that holds one configuration and never moves (tests, the idle regime)."""

    def __init__(self, q: np.ndarray, activity: float = 0.0) -> None:
        self.q = np.asarray(q, dtype=float)
        self.activity = activity
        self.feedback: Feedback | None = None

    def user_state(self, step: int) -> UserState:
        return UserState(0.0, self.q.copy(), self.q.copy(), self.activity)

    def publish(self, feedback: Feedback) -> None:
        self.feedback = feedback


class ReplayedUser:
    """Feeds back the user states recorded during a session, step by step."""

    def __init__(self, events: list[InteractionEvent]) -> None:
        self._by_step = {e.step: e.state for e in events}
        self.feedback: list[Feedback] = []

    def user_state(self, step: int) -> UserState | None:
        return self._by_step.get(step)

    def publish(self, feedback: Feedback) -> None:
        self.feedback.append(feedback)
