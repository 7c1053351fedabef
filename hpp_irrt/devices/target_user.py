"""A simulated user moving a target through a scene (interactive locomotion, paper §4.2).

The user of the interactive locomotion planner does not guide a robot along a path: they
move a *target* — where the character should go — from place to place, stop there a
while, and move on. :class:`TargetUser` plays such a user on a 2-D position space: a tour
of stops ``(x, y)`` with a hold time at each, the target moving between consecutive stops
along the straight segment (through walls and furniture if the stops are on either side:
the hand on a device is not stopped by the scene) with minimum-jerk timing (Flash & Hogan
1985) at ``speed`` m/s on average, plus a small hand tremor.

:meth:`TargetUser.tour` draws a tour in a problem's position space, seeded: stops at least
``min_hop`` apart (so the tour goes from room to room), most of them collision free, a share
``obstacle_share`` inside obstacles (furniture, walls: the planner must go to the nearest
free position), holds uniform in ``hold``.

``read(t)`` is a pure function of ``t``: the same seed gives the same user.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..spaces.configuration_space import ConfigurationSpace
from .base import Device, DeviceSample
from .errors import DeviceError
from .simulated_user import minimum_jerk


@dataclass(frozen=True)
class TourOptions:
    """How :meth:`TargetUser.tour` draws a tour.

    Attributes:
        stops: number of stops after the start.
        min_hop: least distance (m) between consecutive stops.
        obstacle_share: share of stops inside obstacles.
        hold: range of the hold time at a stop (s).
        speed: mean speed of the target between stops (m/s).
        tremor: RMS amplitude of the hand's tremor (m).
    """

    stops: int = 8
    min_hop: float = 2.5
    obstacle_share: float = 0.25
    hold: tuple[float, float] = (1.0, 4.0)
    speed: float = 0.8
    tremor: float = 0.002


class TargetUser(Device):
    """A user moving a 2-D target along a tour of stops (see the module docstring).

    Args:
        space: a 2-D position space (``translation2d``).
        stops: ``(N, 2)`` positions, the first where the target starts.
        holds: ``(N,)`` hold times (s) at each stop (the last one is held forever).
        speed: mean speed between stops (m/s).
        tremor: RMS amplitude of the tremor (m), 8–12 Hz.
        seed: seed of the tremor.
        start_delay: time holding the first stop before the first move (s); added to
            ``holds[0]``.
    """

    name = "target user"
    in_process = False

    def __init__(
        self,
        space: ConfigurationSpace,
        stops: np.ndarray,
        holds: np.ndarray | list[float] | None = None,
        speed: float = 0.8,
        tremor: float = 0.002,
        seed: int = 0,
        start_delay: float = 0.0,
    ) -> None:
        if space.nq != 2:
            raise DeviceError(f"a target user moves a 2-D target: the space has nq {space.nq}")
        super().__init__(2)
        self.space = space
        stops = np.atleast_2d(np.asarray(stops, dtype=float))
        if stops.ndim != 2 or stops.shape[1] != 2 or len(stops) < 1:
            raise DeviceError(f"stops must have shape (N >= 1, 2), got {stops.shape}")
        if not np.isfinite(stops).all():
            raise DeviceError("stops contain NaN or infinite values")
        holds = np.zeros(len(stops)) if holds is None else np.asarray(holds, dtype=float)
        if holds.shape != (len(stops),) or not (np.isfinite(holds).all() and (holds >= 0).all()):
            raise DeviceError(f"holds must be {len(stops)} times >= 0 s, got {holds.tolist()}")
        if not (np.isfinite(speed) and speed > 0):
            raise DeviceError(f"speed must be > 0 m/s, got {speed}")
        self.stops, self.holds, self.speed = stops, holds.copy(), float(speed)
        self.holds[0] += float(start_delay)
        lengths = np.linalg.norm(np.diff(stops, axis=0), axis=1)
        self.moves = lengths / self.speed
        starts, arrivals, t = [], [0.0], 0.0
        for i, move in enumerate(self.moves):
            t += self.holds[i]
            starts.append(t)
            t += move
            arrivals.append(t)
        self.move_starts, self.arrivals = np.array(starts), np.array(arrivals)
        rng = np.random.default_rng(seed)
        self._omega = 2 * np.pi * rng.uniform(8.0, 12.0, size=(2, 3))
        self._phase = rng.uniform(0.0, 2 * np.pi, size=(2, 3))
        self._amplitude = float(tremor) / np.sqrt(3.0)
        self._last: float | None = None

    @classmethod
    def tour(
        cls,
        problem,
        seed: int = 0,
        options: TourOptions | None = None,
        start: np.ndarray | None = None,
    ) -> TargetUser:
        """A seeded tour of ``problem``'s position space (a ``translation2d`` problem): see
        the module docstring."""
        options = options if options is not None else TourOptions()
        space = problem.space
        rng = np.random.default_rng(seed)
        current = np.asarray(problem.q_start if start is None else start, dtype=float)[:2]
        stops, holds = [current], [rng.uniform(*options.hold)]
        lower, upper = space.lower[:2], space.upper[:2]
        for _ in range(options.stops):
            inside = rng.random() < options.obstacle_share
            for _attempt in range(64):
                Q = rng.uniform(lower, upper, size=(64, 2))
                far = np.linalg.norm(Q - current, axis=1) >= options.min_hop
                hit = problem.checker.collisions(Q)
                ok = far & (hit if inside else ~hit)
                if ok.any():
                    current = Q[np.flatnonzero(ok)[0]]
                    break
            stops.append(current)
            holds.append(rng.uniform(*options.hold))
        return cls(
            space, np.array(stops), np.array(holds), options.speed, options.tremor, seed=seed
        )

    @property
    def duration(self) -> float:
        """Time (s) at which the target reaches the last stop."""
        return float(self.arrivals[-1])

    def nominal(self, t: float) -> np.ndarray:
        """The target at time ``t`` without tremor."""
        if len(self.stops) == 1 or t <= self.move_starts[0]:
            return self.stops[0].copy()
        i = int(np.searchsorted(self.move_starts, t, side="right")) - 1
        tau = (t - self.move_starts[i]) / max(self.moves[i], 1e-12)
        s = minimum_jerk(tau)
        return self.stops[i] + s * (self.stops[i + 1] - self.stops[i])

    def position(self, t: float) -> np.ndarray:
        """The target at time ``t`` (tremor included), clamped into the bounds."""
        tremor = self._amplitude * np.sin(self._omega * t + self._phase).sum(axis=1)
        q = self.nominal(t) + tremor
        return np.clip(q, self.space.lower[:2], self.space.upper[:2])

    def start(self) -> None:
        self._last = None

    def read(self, t: float) -> DeviceSample | None:
        t = float(t)
        if self._last is not None and t <= self._last:
            return None
        self._last = t
        return DeviceSample(t, self.position(t))
