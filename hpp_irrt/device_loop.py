"""The device loop: polls a device at a fixed rate, filters its samples, shares the user's state.

It runs in its own **process** (``multiprocessing``, fork) by default: Pinocchio's
collision calls hold the GIL, and a Python thread aiming at 1 kHz next to a planner gets
only ~140 Hz (NOTES.md). Devices that must live in the main process (notebook widgets)
run it in a thread. Either way the loop and the planner share only a small block of
shared memory (:class:`SharedState`): the user's state one way, ``Fa`` the other.

Each tick (period ``1/rate`` s; sleep then spin to the deadline):

1. ``device.read(t)``; a sample is **rejected** (counted, loop goes on) when it holds
   NaN/inf, has the wrong size, lies farther than ``bounds_margin`` outside the bounds, or
   jumps farther than ``max_jump`` (metric units) from the previous accepted sample;
2. ``q_before`` is the accepted sample ``horizon`` seconds old (for ``Fu``); the user is
   *moving* while the speed over the horizon exceeds ``idle_speed`` (m/s of the metric),
   and ``activity`` decays linearly from 1 to 0 over ``idle_timeout`` s after the last
   motion;
3. no accepted sample for ``stale_timeout`` s: the device is *stale* (closed tab, unplugged)
   and activity is 0 — the planner runs as RRT — until samples come back;
   ``DeviceDisconnected`` (or any error) from the device ends the loop: disconnected;
4. the planner's latest ``Fa`` is passed to ``device.send_force`` (haptic rendering,
   simulated compliance).

The loop's log (every sample with its verdict, periods, counters) comes back to the
session when it stops.
"""

from __future__ import annotations

import logging
import multiprocessing as mp
import threading
import time
import traceback
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from .devices.base import Device
from .devices.errors import DeviceDisconnected
from .spaces.configuration_space import ConfigurationSpace

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class DeviceLoopOptions:
    """Constants of the device loop.

    Attributes:
        rate: target loop rate (Hz); haptic devices want 1 kHz.
        horizon: window (s) of the user pseudo-force ``Fu = q_user ⊖ q(t − horizon)``.
        idle_speed: speed (metric units/s) under which the user counts as not moving.
        idle_timeout: seconds over which activity decays to 0 after the last motion.
        stale_timeout: seconds without an accepted sample after which the device is stale.
        max_jump: largest distance (metric units) between consecutive samples; farther is
            an outlier and rejected.
        bounds_margin: how far (m) outside the bounds a sample may lie before rejection
            (a user may overshoot a little; planners clip their samples anyway).
        process: run the loop in its own process (default: unless the device must stay in
            the main process).
    """

    rate: float = 1000.0
    horizon: float = 0.5
    idle_speed: float = 0.02
    idle_timeout: float = 1.0
    stale_timeout: float = 0.5
    max_jump: float = 0.5
    bounds_margin: float = 0.5
    process: bool | None = None

    def __post_init__(self) -> None:
        for name in ("rate", "horizon", "idle_timeout", "stale_timeout", "max_jump"):
            if not getattr(self, name) > 0:
                raise ValueError(f"DeviceLoopOptions.{name} must be > 0, got {getattr(self, name)}")


# Layout of the shared block (float64): header, then q, q_before, fa.
_SEQ, _T, _ACTIVITY, _CONNECTED, _STALE, _SAMPLES, _REJECTED, _TICKS, _STOP, _FA_SEQ, _STARTED = (
    range(11)
)
_HEADER = 12


class SharedState:
    """A seqlock-protected float64 block shared by the device loop and the planner."""

    def __init__(self, nq: int, nv: int, process: bool) -> None:
        size = _HEADER + 2 * nq + nv
        self._raw = mp.get_context("fork").RawArray("d", size) if process else None
        self.block = np.frombuffer(self._raw, dtype=np.float64) if process else np.zeros(size)
        self.nq, self.nv = nq, nv
        self.block[_CONNECTED] = 1.0

    def _q(self) -> slice:
        return slice(_HEADER, _HEADER + self.nq)

    def _q_before(self) -> slice:
        return slice(_HEADER + self.nq, _HEADER + 2 * self.nq)

    def _fa(self) -> slice:
        return slice(_HEADER + 2 * self.nq, _HEADER + 2 * self.nq + self.nv)

    # writer side: the device loop
    def write_user(
        self, t: float, q: np.ndarray, q_before: np.ndarray, activity: float, stale: bool
    ) -> None:
        b = self.block
        b[_SEQ] += 1.0  # odd: writing
        b[_T], b[_ACTIVITY], b[_STALE] = t, activity, float(stale)
        b[self._q()], b[self._q_before()] = q, q_before
        b[_STARTED] = 1.0
        b[_SEQ] += 1.0  # even: consistent

    # reader side: the planner
    def read_user(self) -> tuple[float, np.ndarray, np.ndarray, float, bool, bool] | None:
        b = self.block
        for _ in range(1000):
            seq = b[_SEQ]
            if seq % 2:
                continue
            t, activity, stale, started = b[_T], b[_ACTIVITY], b[_STALE], b[_STARTED]
            q, q_before = b[self._q()].copy(), b[self._q_before()].copy()
            connected = bool(b[_CONNECTED])
            if b[_SEQ] == seq:
                return (
                    (float(t), q, q_before, float(activity), bool(stale), connected)
                    if started
                    else None
                )
        return None

    def write_force(self, fa: np.ndarray) -> None:
        self.block[self._fa()] = fa
        self.block[_FA_SEQ] += 1.0

    def read_force(self) -> tuple[float, np.ndarray]:
        return float(self.block[_FA_SEQ]), self.block[self._fa()].copy()

    def counter(self, index: int) -> float:
        return float(self.block[index])

    def set(self, index: int, value: float) -> None:
        self.block[index] = value

    @property
    def stop_requested(self) -> bool:
        return bool(self.block[_STOP])


@dataclass
class DeviceLog:
    """What the device loop saw: every sample and its verdict, tick periods, errors."""

    t: list[float] = field(default_factory=list)
    q: list[list[float]] = field(default_factory=list)
    accepted: list[bool] = field(default_factory=list)
    reasons: dict[str, int] = field(default_factory=dict)
    periods: list[float] = field(default_factory=list)
    stale_episodes: int = 0
    disconnected: bool = False
    error: str = ""
    duration: float = 0.0

    @property
    def samples(self) -> int:
        return sum(self.accepted)

    @property
    def rejected(self) -> int:
        return len(self.accepted) - self.samples

    def rate(self) -> float:
        """Achieved loop rate (Hz)."""
        return len(self.periods) / self.duration if self.duration > 0 else 0.0

    def period_percentile(self, p: float) -> float:
        return float(np.percentile(self.periods, p)) if self.periods else float("nan")

    def summary(self) -> dict:
        return {
            "samples": self.samples,
            "rejected": self.rejected,
            "rejected_reasons": dict(self.reasons),
            "loop_rate_hz": self.rate(),
            "period_p50_ms": 1e3 * self.period_percentile(50),
            "period_p99_ms": 1e3 * self.period_percentile(99),
            "stale_episodes": self.stale_episodes,
            "disconnected": self.disconnected,
            "error": self.error,
        }


class _Filter:
    """Sample validation, the horizon history, activity and staleness."""

    def __init__(self, space: ConfigurationSpace, options: DeviceLoopOptions) -> None:
        self.space, self.options = space, options
        self.history: deque[tuple[float, np.ndarray]] = deque()
        self.last_motion = -np.inf
        self.last_accepted_t = 0.0
        self.stale = False
        m = space.vector_mask
        self.lower = np.where(m, space.lower - options.bounds_margin, -np.inf)
        self.upper = np.where(m, space.upper + options.bounds_margin, np.inf)

    def verdict(self, q) -> str:
        """'' if acceptable, else the reason for rejecting it."""
        q = np.asarray(q, dtype=float)
        if q.shape != (self.space.nq,):
            return "wrong size"
        if not np.all(np.isfinite(q)):
            return "nan"
        if np.any(q < self.lower) or np.any(q > self.upper):
            return "out of range"
        for b in self.space.blocks:
            if b.kind in ("so3", "so2") and abs(np.linalg.norm(q[b.iq : b.iq + b.nq]) - 1.0) > 1e-3:
                return "not a rotation"
        if self.history and self.space.distance(self.history[-1][1], q) > self.options.max_jump:
            return "jump"
        return ""

    def accept(self, t: float, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        q = np.asarray(q, dtype=float).copy()
        self.history.append((t, q))
        while len(self.history) > 2 and self.history[1][0] <= t - self.options.horizon:
            self.history.popleft()
        t_before, q_before = self.history[0]
        span = t - t_before
        if (
            span > 0
            and self.space.distance(q_before, q) / max(span, self.options.horizon)
            > self.options.idle_speed
        ):
            self.last_motion = t
        self.last_accepted_t = t
        self.stale = False
        return q, q_before

    def activity(self, t: float) -> float:
        if self.stale:
            return 0.0
        return float(np.clip(1.0 - (t - self.last_motion) / self.options.idle_timeout, 0.0, 1.0))


def run_device_loop(
    device: Device, space: ConfigurationSpace, shared: SharedState, options: DeviceLoopOptions, out
) -> None:
    """The loop body (see the module docstring); sends its :class:`DeviceLog` to ``out``."""
    record = DeviceLog()
    filt = _Filter(space, options)
    period = 1.0 / options.rate
    q, q_before = None, None
    fa_seq = 0.0
    try:
        device.start()
        t0 = time.perf_counter()
        next_tick, last_tick = t0, t0
        while not shared.stop_requested:
            now = time.perf_counter()
            t = now - t0
            record.periods.append(now - last_tick)
            last_tick = now
            try:
                sample = device.read(t)
            except DeviceDisconnected as exc:
                record.disconnected, record.error = True, str(exc)
                break
            if sample is not None:
                reason = filt.verdict(sample.q)
                record.t.append(float(sample.t))
                record.q.append(
                    np.asarray(sample.q, dtype=float).tolist() if np.size(sample.q) < 64 else []
                )
                record.accepted.append(not reason)
                if reason:
                    record.reasons[reason] = record.reasons.get(reason, 0) + 1
                    shared.set(_REJECTED, shared.counter(_REJECTED) + 1)
                else:
                    q, q_before = filt.accept(float(sample.t), sample.q)
                    shared.set(_SAMPLES, shared.counter(_SAMPLES) + 1)
            if (
                q is not None
                and not filt.stale
                and t - filt.last_accepted_t > options.stale_timeout
            ):
                filt.stale = True
                record.stale_episodes += 1
            if q is not None:
                shared.write_user(filt.last_accepted_t, q, q_before, filt.activity(t), filt.stale)
            seq, fa = shared.read_force()
            if seq != fa_seq:
                fa_seq = seq
                device.send_force(fa)
            shared.set(_TICKS, shared.counter(_TICKS) + 1)
            next_tick += period
            remaining = next_tick - time.perf_counter()
            if remaining < -10 * period:  # fell far behind (suspended): don't try to catch up
                next_tick = time.perf_counter()
            elif remaining > 4e-4:
                time.sleep(remaining - 3e-4)
            while time.perf_counter() < next_tick:
                pass
        record.duration = time.perf_counter() - t0
        record.periods = record.periods[1:]
    except Exception as exc:  # noqa: BLE001 - any device failure ends the loop, reported
        record.disconnected = True
        record.error = f"{type(exc).__name__}: {exc}"
        log.debug("device loop failed:\n%s", traceback.format_exc())
    finally:
        shared.set(_CONNECTED, 0.0)
        try:
            device.close()
        finally:
            out(record)


class DeviceLoop:
    """Runs :func:`run_device_loop` in a process (or a thread) until :meth:`stop`."""

    def __init__(
        self, device: Device, space: ConfigurationSpace, options: DeviceLoopOptions | None = None
    ) -> None:
        self.device, self.space = device, space
        self.options = options or DeviceLoopOptions()
        self.process = (
            self.options.process if self.options.process is not None else not device.in_process
        )
        self.shared = SharedState(space.nq, space.nv, self.process)
        self._worker: mp.process.BaseProcess | threading.Thread | None = None
        self._pipe = None
        self._log: DeviceLog | None = None

    def start(self) -> None:
        if self.process:
            ctx = mp.get_context("fork")
            receive, send = ctx.Pipe(duplex=False)
            self._pipe = receive
            self._worker = ctx.Process(
                target=run_device_loop,
                args=(self.device, self.space, self.shared, self.options, send.send),
                daemon=True,
                name="hpp-irrt-device",
            )
        else:
            self._worker = threading.Thread(
                target=run_device_loop,
                args=(self.device, self.space, self.shared, self.options, self._receive),
                daemon=True,
                name="hpp-irrt-device",
            )
        self._worker.start()

    def _receive(self, record: DeviceLog) -> None:
        self._log = record

    def wait_started(self, timeout: float = 2.0) -> bool:
        """Wait until the first accepted sample is shared (or the loop ended)."""
        deadline = time.perf_counter() + timeout
        while time.perf_counter() < deadline:
            if self.shared.counter(_STARTED) or not self.shared.counter(_CONNECTED):
                return bool(self.shared.counter(_STARTED))
            time.sleep(0.001)
        return False

    def stop(self, timeout: float = 5.0) -> DeviceLog:
        """Stop the loop and return its log (an empty log marked as error if it hung)."""
        self.shared.set(_STOP, 1.0)
        worker = self._worker
        if worker is None:
            return DeviceLog(error="never started")
        if self.process:
            if self._pipe.poll(timeout):
                self._log = self._pipe.recv()
            worker.join(timeout)
            if worker.is_alive():
                worker.terminate()
        else:
            worker.join(timeout)
        self._worker = None
        return self._log or DeviceLog(
            error="the device loop did not report (hung or killed)", disconnected=True
        )

    @property
    def running(self) -> bool:
        """Whether the loop still runs (False once the device failed or disconnected)."""
        return bool(self.shared.counter(_CONNECTED)) and self._worker is not None

    @property
    def ticks(self) -> int:
        return int(self.shared.counter(_TICKS))
