"""The device loop: polls a device at a fixed rate, filters its samples, shares the user's state.

Where it runs
    In its own **process** by default: Pinocchio's collision calls hold the GIL, and a Python
    thread aiming at 1 kHz next to a planner gets only ~140 Hz (NOTES.md). The process is a
    fresh interpreter started by :mod:`hpp_irrt.child_process` (no ``fork``, no re-run of the
    main program, SIGINT ignored). The device is pickled to it: a device whose class is
    defined in the main program (a script, a notebook cell) or that cannot be pickled (a
    lambda inside) is polled in a thread instead, with a warning — define it in a module to
    get the process. Devices that must live in the main process (notebook widgets) always
    use a thread. No start method needs ``fork``.

The channel
    :class:`~hpp_irrt.device_channel.SharedState`: a lock-guarded shared block (a mapped file
    and an ``flock`` between processes), the user's state one way, ``Fa`` the other; an access
    that cannot take the lock within ``lock_timeout`` gives up and is counted.

Each tick (period ``1/rate`` s on a fixed grid; sleep, then — for a device with
``precise_timing`` (haptic arms), in a process — spin to the deadline; a late tick skips the
deadlines it missed rather than bursting to catch up):

1. ``device.read(t)``; a sample is **rejected** (counted, the loop goes on) when it holds
   NaN/inf, has the wrong size, lies farther than ``bounds_margin`` outside the bounds, or
   jumps farther than ``max_jump`` (metric units) from the previous accepted sample (both,
   and ``idle_speed``, relative to the problem's interaction scale by default,
   :mod:`hpp_irrt.scale`). A
   device that *stays* at its new place for ``reanchor_samples`` consecutive samples (a
   clutch, a re-centre, a reconnect) is **re-anchored** there: the sample is accepted and
   the horizon history restarts, so the jump is not taken for user motion; re-anchors are
   counted and reported. A lone outlier is still rejected;
2. ``q_before`` is the accepted sample ``horizon`` seconds old (for ``Fu``); the user is
   *moving* while the speed over the horizon exceeds ``idle_speed`` (metric units/s),
   and ``activity`` decays linearly from 1 to 0 over ``idle_timeout`` s after the last
   motion;
3. no accepted sample for ``stale_timeout`` s: the device is *stale* (closed tab, unplugged)
   and activity is 0 — the planner runs as RRT — until samples come back;
   ``DeviceDisconnected`` (or any error) from the device ends the loop: disconnected;
4. the planner's latest ``Fa`` is passed to ``device.send_force`` (haptic rendering,
   simulated compliance).

The log
    The loop streams its log (every sample with its verdict, tick periods, counters, notes)
    to the session every ``log_period`` s, so a loop that dies loses at most that much. A
    watcher thread in the session's process receives it and notices, within
    ``watch_period`` s, a loop that died (killed, crashed: :attr:`DeviceLoop.lost` says how)
    or stopped ticking for ``stale_timeout`` s (:attr:`DeviceLoop.stalled`). The child ignores
    Ctrl-C (SIGINT): the session stops it.
"""

from __future__ import annotations

import logging
import math
import pickle
import subprocess
import threading
import time
import traceback
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from .child_process import Messages, exit_reason, start_child
from .device_channel import CONNECTED, LOST, READY, STALLED, STARTED, STOP, TICKS, SharedState
from .devices.base import Device, check_scale
from .devices.errors import DeviceDisconnected, DeviceError
from .spaces.configuration_space import ConfigurationSpace

log = logging.getLogger(__name__)

#: Defaults of the thresholds that are lengths, relative to the problem's interaction scale:
#: idle speed (scales/s), largest jump and bounds margin (scales).
RELATIVE_DEFAULTS = {"idle_speed": 0.02, "max_jump": 0.5, "bounds_margin": 0.5}


@dataclass(frozen=True)
class DeviceLoopOptions:
    """Constants of the device loop.

    ``idle_speed``, ``max_jump`` and ``bounds_margin`` are lengths: ``None`` (the default)
    means :data:`RELATIVE_DEFAULTS` × the problem's interaction scale (:meth:`at_scale`, which
    the session calls with ``problem.scale``); a value given is absolute (problem units).

    Attributes:
        rate: target loop rate (Hz); haptic devices want 1 kHz.
        horizon: window (s) of the user pseudo-force ``Fu = q_user ⊖ q(t − horizon)``.
        idle_speed: speed (metric units/s) under which the user counts as not moving.
        idle_timeout: seconds over which activity decays to 0 after the last motion.
        stale_timeout: seconds without an accepted sample after which the device is stale
            (and without a tick after which the loop itself counts as stalled).
        max_jump: largest distance (metric units) between consecutive samples; farther is
            an outlier and rejected (until the device stays there: re-anchor).
        reanchor_samples: consecutive mutually consistent samples after a jump that make the
            loop re-anchor at the device's new place.
        bounds_margin: how far (metric units) outside the bounds a sample may lie before
            rejection (a user may overshoot a little; planners clip their samples anyway).
        process: run the loop in its own process (default: unless the device must stay in
            the main process, or cannot be sent to another one).
        lock_timeout: seconds an access to the shared block waits for its lock before giving
            up (counted).
        log_period: seconds between the log chunks the loop sends (what a killed loop loses).
        watch_period: seconds between the watcher's checks of the loop's health.
        start_timeout: seconds the loop's process may take to start (its imports) before the
            session gives up on it.
        spin: busy-wait the last 0.3 ms of each period (steady ticks, about 0.2 of a core
            more at 1 kHz: on a two-core machine, the planner's share); ``None``: the
            device's ``precise_timing``. Never in a thread, where it would hold the GIL.
    """

    rate: float = 1000.0
    horizon: float = 0.5
    idle_speed: float | None = None
    idle_timeout: float = 1.0
    stale_timeout: float = 0.5
    max_jump: float | None = None
    reanchor_samples: int = 5
    bounds_margin: float | None = None
    process: bool | None = None
    lock_timeout: float = 0.05
    log_period: float = 0.1
    watch_period: float = 0.05
    start_timeout: float = 60.0
    spin: bool | None = None

    def __post_init__(self) -> None:
        for name in (
            "rate",
            "horizon",
            "idle_timeout",
            "stale_timeout",
            "max_jump",
            "reanchor_samples",
            "lock_timeout",
            "log_period",
            "watch_period",
            "start_timeout",
            "idle_speed",
            "bounds_margin",
        ):
            value = getattr(self, name)
            if value is None and name in RELATIVE_DEFAULTS:
                continue
            zero_ok = name in ("idle_speed", "bounds_margin")
            number = isinstance(value, int | float) and bool(np.isfinite(value))
            if not (number and (value >= 0 if zero_ok else value > 0)):
                bound = ">= 0" if zero_ok else "> 0"
                raise ValueError(f"DeviceLoopOptions.{name} must be {bound}, got {value!r}")

    def at_scale(self, scale: float) -> DeviceLoopOptions:
        """A copy whose unset lengths are :data:`RELATIVE_DEFAULTS` × ``scale`` (the problem's
        interaction scale); values already set are kept."""
        scale = check_scale(scale)
        unset = {k: v * scale for k, v in RELATIVE_DEFAULTS.items() if getattr(self, k) is None}
        return replace(self, **unset) if unset else self


@dataclass
class DeviceLog:
    """What the device loop saw: every sample and its verdict, tick periods, errors.

    Attributes:
        reanchors: jumps after which the loop re-anchored at the device's new place.
        give_ups: accesses to the shared block that gave up (both sides).
        notes: what happened, for people (re-anchors, the loop's death...).
        duration: seconds the loop ran.
        cpu_seconds: CPU time of the loop's own thread over that time (its share of a core
            is what it takes from the planner on a small machine).
    """

    t: list[float] = field(default_factory=list)
    q: list[list[float]] = field(default_factory=list)
    accepted: list[bool] = field(default_factory=list)
    reasons: dict[str, int] = field(default_factory=dict)
    periods: list[float] = field(default_factory=list)
    stale_episodes: int = 0
    reanchors: int = 0
    give_ups: int = 0
    notes: list[str] = field(default_factory=list)
    disconnected: bool = False
    error: str = ""
    duration: float = 0.0
    cpu_seconds: float = 0.0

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

    def cpu_share(self) -> float:
        """Cores the loop kept busy on average (its CPU time ÷ its duration)."""
        return self.cpu_seconds / self.duration if self.duration > 0 else 0.0

    def extend(self, chunk: dict[str, Any]) -> None:
        """Append a chunk sent by the loop (samples, periods, notes; running totals)."""
        self.t.extend(chunk["t"])
        self.q.extend(chunk["q"])
        self.accepted.extend(chunk["accepted"])
        self.periods.extend(chunk["periods"])
        self.notes.extend(chunk["notes"])
        for reason, count in chunk["reasons"].items():
            self.reasons[reason] = self.reasons.get(reason, 0) + count
        for key in ("stale_episodes", "reanchors", "give_ups", "duration"):
            setattr(self, key, chunk[key])
        self.cpu_seconds = chunk.get("cpu_seconds", self.cpu_seconds)
        if chunk.get("error"):
            self.disconnected, self.error = True, chunk["error"]
        self.disconnected = self.disconnected or chunk.get("disconnected", False)

    def summary(self) -> dict:
        return {
            "samples": self.samples,
            "rejected": self.rejected,
            "rejected_reasons": dict(self.reasons),
            "loop_rate_hz": self.rate(),
            "period_p50_ms": 1e3 * self.period_percentile(50),
            "period_p99_ms": 1e3 * self.period_percentile(99),
            "loop_cpu_share": self.cpu_share(),
            "stale_episodes": self.stale_episodes,
            "reanchors": self.reanchors,
            "give_ups": self.give_ups,
            "disconnected": self.disconnected,
            "error": self.error,
        }


class _Filter:
    """Sample validation, re-anchoring, the horizon history, activity and staleness (with
    ``options`` at a scale of 1 for the lengths left unset)."""

    def __init__(self, space: ConfigurationSpace, options: DeviceLoopOptions) -> None:
        options = options.at_scale(1.0)
        self.space, self.options = space, options
        self.history: deque[tuple[float, np.ndarray]] = deque()
        self.pending: list[np.ndarray] = []  # consistent samples since a rejected jump
        self.last_motion = -np.inf
        self.last_accepted_t = 0.0
        self.stale = False
        m = space.vector_mask
        # the accepted range per coordinate, as lists: verdict() compares in scalar arithmetic
        self._lower = np.where(m, space.lower - options.bounds_margin, -np.inf).tolist()
        self._upper = np.where(m, space.upper + options.bounds_margin, np.inf).tolist()
        self._rotations = [(b.iq, b.nq) for b in space.blocks if b.kind in ("so3", "so2")]

    def verdict(self, q) -> str:
        """'' if acceptable, else the reason for rejecting it (in scalar arithmetic: this
        runs every tick, on a handful of numbers)."""
        q = np.asarray(q, dtype=float)
        if q.shape != (self.space.nq,):
            return "wrong size"
        values = q.tolist()
        if not all(math.isfinite(x) for x in values):
            return "nan"
        bounds = zip(values, self._lower, self._upper, strict=True)
        if any(x < lo or x > hi for x, lo, hi in bounds):
            return "out of range"
        for iq, nq in self._rotations:
            if abs(math.sqrt(sum(x * x for x in values[iq : iq + nq])) - 1.0) > 1e-3:
                return "not a rotation"
        if self.history and self.space.distance(self.history[-1][1], q) > self.options.max_jump:
            return "jump"
        return ""

    def settled_after_jump(self, q: np.ndarray) -> bool:
        """After a rejected jump: whether the device now stays at its new place."""
        q = np.asarray(q, dtype=float)
        if self.pending and self.space.distance(self.pending[-1], q) > self.options.max_jump:
            self.pending = []
        self.pending.append(q)
        return len(self.pending) >= self.options.reanchor_samples

    def accept(
        self, t: float, q: np.ndarray, reanchor: bool = False
    ) -> tuple[np.ndarray, np.ndarray]:
        q = np.asarray(q, dtype=float).copy()
        self.pending = []
        if reanchor:
            self.history.clear()  # the jump is not the user's motion: no Fu across it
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
        return min(max(1.0 - (t - self.last_motion) / self.options.idle_timeout, 0.0), 1.0)


class _LogStream:
    """The loop's side of its log: accumulates samples, sends them in chunks."""

    def __init__(self, out: Callable[[tuple[str, dict]], None], period: float) -> None:
        self.out, self.period = out, period
        self.stale_episodes = self.reanchors = self.give_ups = 0
        self.duration = 0.0
        self._cpu0 = time.thread_time()
        self.disconnected, self.error = False, ""
        self._next = 0.0
        self._clear()

    def _clear(self) -> None:
        self.t: list[float] = []
        self.q: list[list[float]] = []
        self.accepted: list[bool] = []
        self.periods: list[float] = []
        self.reasons: dict[str, int] = {}
        self.notes: list[str] = []

    def sample(self, t: float, q: Any, reason: str) -> None:
        self.t.append(float(t))
        self.q.append(np.asarray(q, dtype=float).tolist() if np.size(q) < 64 else [])
        self.accepted.append(not reason)
        if reason:
            self.reasons[reason] = self.reasons.get(reason, 0) + 1

    def send(self, now: float, final: bool = False) -> None:
        """Send what accumulated (every ``period`` s, and at the end); raises if the
        session is gone (a broken pipe)."""
        if not final and now < self._next:
            return
        self._next = now + self.period
        chunk = {
            "t": self.t,
            "q": self.q,
            "accepted": self.accepted,
            "periods": self.periods,
            "reasons": self.reasons,
            "notes": self.notes,
            "stale_episodes": self.stale_episodes,
            "reanchors": self.reanchors,
            "give_ups": self.give_ups,
            "duration": self.duration,
            "cpu_seconds": time.thread_time() - self._cpu0,
            "disconnected": self.disconnected,
            "error": self.error,
        }
        self._clear()
        self.out(("final" if final else "chunk", chunk))


def loop_spins(device: Device, options: DeviceLoopOptions, in_thread: bool) -> bool:
    """Whether the loop busy-waits to each deadline: ``options.spin``, or unset the device's
    ``precise_timing`` — never in a thread, where spinning would hold the GIL."""
    if in_thread:
        return False
    return device.precise_timing if options.spin is None else bool(options.spin)


def run_device_loop(
    device: Device,
    space: ConfigurationSpace,
    shared: SharedState,
    options: DeviceLoopOptions,
    out: Callable[[tuple[str, dict]], None],
    in_thread: bool = False,
) -> None:
    """The loop body (see the module docstring); streams its log to ``out``.

    ``in_thread``: the loop runs in a thread of the session's process (never spins).
    """
    spin = loop_spins(device, options, in_thread)
    stream = _LogStream(out, options.log_period)
    filt = _Filter(space, options)
    period = 1.0 / options.rate
    q, q_before = None, None
    fa_seq = 0.0
    samples = rejected = ticks = 0
    t0 = time.perf_counter()
    try:
        device.start()
        shared.set(READY, 1.0)
        t0 = time.perf_counter()
        next_tick, last_tick = t0, None
        while True:
            now = time.perf_counter()
            t = now - t0
            if last_tick is not None:
                stream.periods.append(now - last_tick)
            last_tick = now
            try:
                sample = device.read(t)
            except DeviceDisconnected as exc:
                stream.disconnected, stream.error = True, str(exc)
                break
            if sample is not None:
                reason = filt.verdict(sample.q)
                if reason == "jump" and filt.settled_after_jump(sample.q):
                    reason = ""
                    jump = space.distance(filt.history[-1][1], np.asarray(sample.q, dtype=float))
                    stream.reanchors += 1
                    stream.notes.append(
                        f"t = {sample.t:.3f} s: the device jumped {jump:.3g} and stayed there: "
                        "re-anchored at its new place"
                    )
                    q, q_before = filt.accept(float(sample.t), sample.q, reanchor=True)
                    samples += 1
                elif reason:
                    rejected += 1
                else:
                    q, q_before = filt.accept(float(sample.t), sample.q)
                    samples += 1
                stream.sample(sample.t, sample.q, reason)
            if (
                q is not None
                and not filt.stale
                and t - filt.last_accepted_t > options.stale_timeout
            ):
                filt.stale = True
                stream.stale_episodes += 1
            ticks += 1
            reply = shared.exchange(
                filt.last_accepted_t,
                q,
                q_before,
                filt.activity(t),
                filt.stale,
                (samples, rejected, ticks),
            )
            if reply is not None:
                stop, seq, fa = reply
                if stop:
                    break
                if seq != fa_seq:
                    fa_seq = seq
                    device.send_force(fa)
            stream.duration, stream.give_ups = time.perf_counter() - t0, shared.give_ups
            stream.send(now)
            next_tick += period
            remaining = next_tick - time.perf_counter()
            if remaining < 0:  # late (descheduled): skip the ticks missed, no burst to catch up
                next_tick += period * np.ceil(-remaining / period)
                remaining = next_tick - time.perf_counter()
            if remaining > 4e-4 or (not spin and remaining > 0):
                time.sleep(remaining - 3e-4 if spin else remaining)
            while spin and time.perf_counter() < next_tick:
                pass
    except (BrokenPipeError, EOFError):  # the session is gone: nobody to report to
        shared.set(CONNECTED, 0.0)
        return
    except Exception as exc:  # noqa: BLE001 - any device failure ends the loop, reported
        stream.disconnected = True
        stream.error = f"{type(exc).__name__}: {exc}"
        log.debug("device loop failed:\n%s", traceback.format_exc())
    finally:
        shared.set(CONNECTED, 0.0)
    stream.duration, stream.give_ups = time.perf_counter() - t0, shared.give_ups
    try:
        device.close()
    except Exception as exc:  # noqa: BLE001 - reported with the log
        stream.notes.append(f"closing the device failed: {type(exc).__name__}: {exc}")
    stream.send(time.perf_counter(), final=True)


_EMPTY_CHUNK: dict[str, Any] = {
    "t": [],
    "q": [],
    "accepted": [],
    "periods": [],
    "reasons": {},
    "notes": [],
    "stale_episodes": 0,
    "reanchors": 0,
    "give_ups": 0,
    "duration": 0.0,
}


def _child_main(header: dict[str, Any], payload: bytes, log_fd: int) -> None:
    """The device-loop process: attach the block, rebuild the device, run, report."""
    out = Messages(log_fd)
    shared = SharedState.attach(header["path"], header["nq"], header["nv"], header["lock_timeout"])
    try:
        try:
            device, space, options = pickle.loads(payload)
        except Exception as exc:  # noqa: BLE001 - reported to the session
            shared.set(CONNECTED, 0.0)
            error = (
                f"the device cannot be rebuilt in the device-loop process ({type(exc).__name__}: "
                f"{exc}); define what it uses in a module, or pass "
                "DeviceLoopOptions(process=False) to poll it in a thread"
            )
            out.send(("final", {**_EMPTY_CHUNK, "disconnected": True, "error": error}))
            return
        run_device_loop(device, space, shared, options, out.send)
    except (BrokenPipeError, OSError):  # the session is gone
        pass
    finally:
        shared.close()
        out.close()


class DeviceLoop:
    """Runs :func:`run_device_loop` in a process (or a thread) until :meth:`stop`.

    ``shared_with_processes``: put the block in a file even for a loop in a thread, so that a
    planner in another process can read it. ``scale``: the problem's interaction scale, which
    the options' unset lengths are relative to.

    Attributes:
        process: whether the loop runs in its own process.
        pid: that process's id (``None`` for a thread).
        log: the loop's log as received so far (complete once stopped).
        lost: why the loop ended abnormally (its process died, it hung), else ``None``.
        stalled: whether the loop has not ticked for ``stale_timeout`` s.
    """

    def __init__(
        self,
        device: Device,
        space: ConfigurationSpace,
        options: DeviceLoopOptions | None = None,
        shared_with_processes: bool = False,
        scale: float = 1.0,
    ) -> None:
        self.device, self.space = device, space
        self.options = (options or DeviceLoopOptions()).at_scale(scale)
        self._payload: bytes | None = None
        if self.options.process is False or (self.options.process is None and device.in_process):
            self.process = False
        else:
            self._payload = self._pickled(required=bool(self.options.process))
            self.process = self._payload is not None
        lock_timeout = self.options.lock_timeout
        self.shared = (
            SharedState.create(space.nq, space.nv, lock_timeout)
            if self.process or shared_with_processes
            else SharedState(space.nq, space.nv, lock_timeout)
        )
        self.log = DeviceLog()
        self.lost: str | None = None
        self.stalled = False
        self.pid: int | None = None
        self._worker: Any = None
        self._messages: Messages | None = None
        self._watcher: threading.Thread | None = None
        self._final = threading.Event()
        self._started_at = 0.0

    def _pickled(self, required: bool) -> bytes | None:
        """The device, space and options for the loop's process; ``None`` (a warning: the
        loop runs in a thread) if they cannot go there, or an error when ``required``."""
        cls = type(self.device)
        if cls.__module__ == "__main__":
            why = (
                f"its class {cls.__name__} is defined in the main program (a script, a "
                "notebook cell, a REPL), which the device-loop process does not import"
            )
        else:
            try:
                return pickle.dumps((self.device, self.space, self.options))
            except Exception as exc:  # noqa: BLE001 - any pickling failure, explained
                why = f"it cannot be pickled ({type(exc).__name__}: {exc})"
        if required:
            raise DeviceError(
                f"device {self.device.name!r} cannot be sent to the device-loop process: {why}; "
                "define it in a module, or pass DeviceLoopOptions(process=False) (a thread)"
            )
        log.warning(
            "device %r: %s, so it is polled in a thread of this process (a lower rate while "
            "the planner runs); define it in a module for a process of its own",
            self.device.name,
            why,
        )
        return None

    def start(self) -> None:
        """Start the loop and the watcher that receives its log."""
        if self.process:
            header = {
                "path": self.shared.path,
                "nq": self.space.nq,
                "nv": self.space.nv,
                "lock_timeout": self.options.lock_timeout,
            }
            self._worker, self._messages = start_child(
                f"{__name__}:_child_main", header, self._payload
            )
            self.pid = self._worker.pid
        else:
            self._worker = threading.Thread(
                target=run_device_loop,
                args=(self.device, self.space, self.shared, self.options, self._receive, True),
                daemon=True,
                name="hpp-irrt-device",
            )
            self._worker.start()
        self._started_at = time.monotonic()
        self._watcher = threading.Thread(target=self._watch, daemon=True, name="hpp-irrt-watch")
        self._watcher.start()

    def _alive(self) -> bool:
        if self.process:
            return self._worker.poll() is None
        return self._worker.is_alive()

    def _receive(self, message: tuple[str, dict]) -> None:
        kind, chunk = message
        self.log.extend(chunk)
        for note in chunk["notes"]:
            log.warning("device %r: %s", self.device.name, note)
        if kind == "final":
            self._final.set()

    def _flag(self, index: int, value: bool) -> None:
        """Tell the planner (through the block) what the watcher found."""
        for _ in range(20):  # a give-up is brief: try again
            if self.shared.set(index, float(value)):
                return

    def _lose(self, reason: str) -> None:
        if self.lost is None and not self._final.is_set():
            elapsed = time.monotonic() - self._started_at
            self.lost = f"the device loop {reason} ({elapsed:.2f} s after it started)"
            self.log.disconnected, self.log.error = True, self.lost
            self.log.notes.append(self.lost)
            log.warning("device %r: %s", self.device.name, self.lost)
            self._flag(LOST, True)

    def _watch(self) -> None:
        """Receive the log; notice a loop that died or stopped ticking."""
        period = self.options.watch_period
        last_ticks, last_change = None, time.monotonic()
        eof = False
        while not self._final.is_set():
            if self._messages is not None and not eof:
                try:
                    for message in self._messages.receive(period):
                        self._receive(message)
                except (EOFError, OSError):
                    eof = True
            else:
                self._final.wait(period)
            if self._final.is_set():
                break
            if not self._alive():
                if self.process:
                    self._lose(f"process died: {exit_reason(self._worker.poll())}")
                else:
                    self._lose("thread ended without reporting")
                break
            ticks = self.shared.get(TICKS)
            now = time.monotonic()
            if ticks is not None and ticks != last_ticks:
                if self.stalled:
                    log.warning("device %r: the device loop is ticking again", self.device.name)
                    self._flag(STALLED, False)
                self.stalled, last_ticks, last_change = False, ticks, now
            elif last_ticks and not self.stalled and now - last_change > self.options.stale_timeout:
                self.stalled = True
                self._flag(STALLED, True)
                log.warning(
                    "device %r: the device loop has not ticked for %.2f s",
                    self.device.name,
                    now - last_change,
                )

    def wait_started(self, timeout: float = 2.0) -> bool:
        """Wait until the first accepted sample is shared (``timeout`` s after the loop's
        process is up, which may take ``start_timeout`` s); False if it did not come or the
        loop ended."""
        deadline = time.monotonic() + self.options.start_timeout
        ready = False
        while time.monotonic() < deadline and self.running:
            if not ready and self.shared.get(READY):
                ready, deadline = True, time.monotonic() + timeout
            if ready and self.shared.get(STARTED):
                return True
            time.sleep(0.001)
        return False

    def stop(self, timeout: float = 5.0) -> DeviceLog:
        """Stop the loop and return its log (marked with the error if it died or hung)."""
        worker = self._worker
        if worker is None:
            return DeviceLog(error="never started")
        self.shared.set(STOP, 1.0)
        self._final.wait(timeout)
        if self.process:
            try:
                worker.wait(timeout if self._final.is_set() else 0.1)
            except subprocess.TimeoutExpired:
                worker.kill()
                worker.wait(1.0)
        else:
            worker.join(timeout)
        if not self._final.is_set():
            self._lose("did not report when stopped (hung or killed)")
        self._final.set()
        if self._watcher is not None:
            self._watcher.join(1.0)
        if self._messages is not None:
            self._messages.close()
            self._messages = None
        self._worker = None
        if self.process:  # the reader's give-ups; a thread's loop counted both sides already
            self.log.give_ups += self.shared.give_ups
        self.shared.close(unlink=True)
        return self.log

    @property
    def running(self) -> bool:
        """Whether the loop still runs (False once it ended, failed or was lost)."""
        return self._worker is not None and not self._final.is_set() and self.lost is None

    @property
    def ticks(self) -> int:
        return int(self.shared.get(TICKS) or 0)
