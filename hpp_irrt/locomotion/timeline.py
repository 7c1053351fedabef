"""The root motion of a live session: timed root trajectories end to end in session time.

Each iteration of the interactive planner adds a :class:`~.trajectory.RootTrajectory`
starting at its *join* time; it holds from there until the next one's join (a trajectory
that ends before the next join leaves the character at rest at its end). Joins keep the
motion continuous: a new trajectory starts where the timeline is at its join time, with its
forward speed, and its heading θ is shifted by a multiple of 2π so that θ stays unwrapped
across trajectories.

:meth:`RootTimeline.join_state` finds the first instant at or after a time where a new
trajectory can take over without a jump: walking forward along the heading (the new path
starts along it at that speed) or at rest; inside a turn in place (the character turns
with no forward speed) it is the end of that turn, where the character is at rest.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .root_path import to_planar
from .trajectory import RootTrajectory

#: below this forward speed (m/s) and turning rate (rad/s) the root counts as at rest
REST_SPEED = 1e-6


@dataclass
class TimelinePiece:
    """A trajectory from session time ``start``, heading shifted by ``theta_offset``, and
    the planned path it follows (``path``, parameter ``path_start`` at the trajectory's
    start), kept to brake along it."""

    start: float
    trajectory: RootTrajectory
    theta_offset: float
    path: object = None
    #: what the trajectory walks to (the interactive planner's goal), if anything
    goal: np.ndarray | None = None

    @property
    def end(self) -> float:
        return self.start + self.trajectory.duration


@dataclass(frozen=True)
class JoinState:
    """Where the root is at session time ``t``: pose ``(x, y, θ)`` (θ unwrapped), the
    planar configuration, body-frame controls ``(v, ω, v_l)``, and the piece walked (``-1``:
    at the initial rest pose) with its trajectory's time ``tau``."""

    t: float
    pose: np.ndarray
    q: np.ndarray
    controls: np.ndarray
    piece: int
    tau: float

    @property
    def speed(self) -> float:
        return float(self.controls[0])

    @property
    def at_rest(self) -> bool:
        return bool(np.all(np.abs(self.controls) <= REST_SPEED))


class RootTimeline:
    """The session's root motion (see the module docstring), starting at rest at ``pose0``
    ``(x, y, θ)``."""

    def __init__(self, pose0: np.ndarray, keep_history: bool = True) -> None:
        self.pose0 = np.asarray(pose0, dtype=float).copy()
        self.pieces: list[TimelinePiece] = []
        self._dropped = 0
        #: ``(piece, until)``: each pruned piece and the session time it held until (the
        #: played root motion, for re-checking it; kept if ``keep_history``)
        self.history: list[tuple[TimelinePiece, float]] = []
        self.keep_history = keep_history
        #: samples already evaluated, by time (µs): the animator reads every frame several
        #: times (look-ahead, joins); a trajectory added at ``t`` forgets those from ``t``
        self._cache: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    @property
    def added(self) -> int:
        """Trajectories added so far (pruned ones included)."""
        return self._dropped + len(self.pieces)

    @property
    def motion_end(self) -> float:
        """Session time when the last trajectory comes to rest (0 before the first)."""
        return self.pieces[-1].end if self.pieces else 0.0

    def _index(self, t: np.ndarray) -> np.ndarray:
        starts = np.array([p.start for p in self.pieces])
        return np.searchsorted(starts, t, side="right") - 1

    def sample(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Root poses ``(n, 3)``, controls ``(n, 3)`` and whether the root is moving, at
        session ``times``."""
        times = np.atleast_1d(np.asarray(times, dtype=float))
        keys = np.rint(times * 1e6).astype(np.int64).tolist()
        cached = [self._cache.get(k) for k in keys]
        todo = np.array([i for i, c in enumerate(cached) if c is None], dtype=np.int64)
        body = np.empty((times.size, 3))
        controls = np.empty((times.size, 3))
        done = np.array([i for i, c in enumerate(cached) if c is not None], dtype=np.int64)
        if done.size:
            body[done] = np.array([cached[i][0] for i in done])
            controls[done] = np.array([cached[i][1] for i in done])
        if todo.size:
            b, c = self._evaluate(times[todo])
            body[todo], controls[todo] = b, c
            for j, i in enumerate(todo):
                self._cache[keys[i]] = (b[j], c[j])
        moving = np.any(np.abs(controls) > REST_SPEED, axis=1)
        return body, controls, moving

    def _evaluate(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        body = np.repeat(self.pose0[None], times.size, 0)
        controls = np.zeros((times.size, 3))
        if not self.pieces:
            return body, controls
        k = self._index(times)
        for i in np.unique(k[k >= 0]):
            mask = k == i
            piece = self.pieces[i]
            tau = times[mask] - piece.start
            body[mask] = piece.trajectory(tau)
            body[mask, 2] += piece.theta_offset
            c = piece.trajectory.controls(tau)
            c[tau >= piece.trajectory.duration] = 0.0
            controls[mask] = c
        return body, controls

    def state(self, t: float) -> JoinState:
        """The root at session time ``t``."""
        body, controls, _ = self.sample(np.array([t]))
        k = int(self._index(np.array([t]))[0]) if self.pieces else -1
        tau = t - self.pieces[k].start if k >= 0 else 0.0
        return JoinState(float(t), body[0], to_planar(body[0])[0], controls[0], k, float(tau))

    def join_state(self, t: float, min_speed: float = 0.05, step: float = 1 / 30) -> JoinState:
        """The first instant at or after ``t``, on the grid ``t + k·step``, where a new
        trajectory can take over (module docstring): at rest, or walking forward at
        ``min_speed`` m/s or more with no lateral speed (else the end of the motion)."""
        state = self.state(t)
        if state.piece < 0 or self._joinable(state.controls[None], min_speed)[0]:
            return state
        end = self.pieces[state.piece].end
        times = t + step * np.arange(1, int(np.ceil((end - t) / step)) + 1)
        _, controls, _ = self.sample(times)
        ok = np.flatnonzero(self._joinable(controls, min_speed))
        return self.state(float(times[ok[0]]) if ok.size else end)

    @staticmethod
    def _joinable(controls: np.ndarray, min_speed: float) -> np.ndarray:
        v, lateral = controls[:, 0], controls[:, 2]
        rest = np.all(np.abs(controls) <= REST_SPEED, axis=1)
        return rest | ((v >= min_speed) & (np.abs(lateral) <= 1e-3 * np.maximum(v, 1e-9)))

    def played(self, until: float) -> list[tuple[TimelinePiece, float, float]]:
        """Every piece with the interval ``[from, to)`` of session time it held, up to
        ``until`` (pruned pieces included if ``keep_history``)."""
        spans = [(p, p.start, end) for p, end in self.history]
        for i, p in enumerate(self.pieces):
            end = self.pieces[i + 1].start if i + 1 < len(self.pieces) else until
            if p.start < until:
                spans.append((p, p.start, min(end, until)))
        return spans

    def add(
        self,
        start: float,
        trajectory: RootTrajectory,
        path: object = None,
        goal: np.ndarray | None = None,
    ) -> TimelinePiece:
        """Let ``trajectory`` take over at session time ``start`` (dropping any trajectory
        that would start later); its heading is shifted to continue the timeline's."""
        while self.pieces and self.pieces[-1].start >= start:
            self.pieces.pop()
        before = self.state(start).pose[2]
        cut = int(np.rint(start * 1e6))
        self._cache = {k: v for k, v in self._cache.items() if k < cut}
        theta0 = float(trajectory(np.array([0.0]))[0, 2])
        offset = 2 * np.pi * np.round((before - theta0) / (2 * np.pi))
        piece = TimelinePiece(float(start), trajectory, float(offset), path, goal)
        self.pieces.append(piece)
        return piece

    def prune(self, before: float) -> None:
        """Forget the trajectories that are over before session time ``before``."""
        while len(self.pieces) > 1 and self.pieces[1].start <= before:
            piece = self.pieces.pop(0)
            if self.keep_history:
                self.history.append((piece, self.pieces[0].start))
            self._dropped += 1
        cut = int(np.rint(before * 1e6))
        self._cache = {k: v for k, v in self._cache.items() if k >= cut}
