"""Replay of a recorded device log: the samples a device returned, at their times.

A log is ``t`` (M,) device times in seconds, non-decreasing, and ``Q`` (M, nq) the
configurations (what :meth:`hpp_irrt.devices.base.DeviceHistory.arrays` returns).
``read(t)`` returns the latest recorded sample ``k = max{i : tᵢ ≤ t}`` — with its
*recorded* time, so a replay reproduces the timestamps — or ``None`` when there is none yet
or it was already returned. When the loop polls more slowly than the recording, the
samples in between are skipped, as a live device's would be. Among equal times the last
sample wins.

Files are ``.npz`` archives with arrays ``t`` and ``q`` (written by
:meth:`ReplayDevice.save` or ``numpy.savez``).
"""

from __future__ import annotations

import logging
import zipfile
from pathlib import Path
from typing import IO

import numpy as np

from ..spaces.configuration_space import ConfigurationSpace
from .base import Device, DeviceSample
from .errors import DeviceError

log = logging.getLogger(__name__)


class ReplayDevice(Device):
    """Replays recorded samples ``(t, Q)`` (see the module docstring).

    Args:
        t: recorded device times (M,), s, finite and non-decreasing, M ≥ 1.
        Q: recorded configurations (M, nq), finite.
        space: if given, the configurations must have its ``nq`` (a log from another
            problem is refused) and their rotations unit norm.
        source: where the log came from, for error messages.
    """

    name = "replay"
    in_process = False

    def __init__(
        self,
        t: np.ndarray,
        Q: np.ndarray,
        space: ConfigurationSpace | None = None,
        source: str = "replay log",
    ) -> None:
        self.source = source
        times, configurations = self._validated(t, Q, space)
        super().__init__(configurations.shape[1])
        self.times, self.configurations = times, configurations
        self._last: int = -1

    def _validated(
        self, t: np.ndarray, Q: np.ndarray, space: ConfigurationSpace | None
    ) -> tuple[np.ndarray, np.ndarray]:
        where = self.source
        try:
            t = np.asarray(t, dtype=float)
            Q = np.asarray(Q, dtype=float)
        except (TypeError, ValueError) as exc:
            raise DeviceError(f"{where}: times and configurations must be numbers: {exc}") from exc
        if t.ndim != 1 or t.size == 0:
            raise DeviceError(f"{where}: times must be a non-empty 1-D array, got shape {t.shape}")
        if Q.ndim != 2 or Q.shape[0] != t.size:
            raise DeviceError(
                f"{where}: configurations must have shape ({t.size}, nq) to match the "
                f"{t.size} times, got {Q.shape}"
            )
        if not np.all(np.isfinite(t)):
            raise DeviceError(f"{where}: time {int(np.flatnonzero(~np.isfinite(t))[0])} is NaN/inf")
        back = np.flatnonzero(np.diff(t) < 0)
        if back.size:
            i = int(back[0]) + 1
            raise DeviceError(
                f"{where}: times must be non-decreasing: t[{i}] = {t[i]:.6g} < t[{i - 1}] = "
                f"{t[i - 1]:.6g}"
            )
        bad = np.flatnonzero(~np.all(np.isfinite(Q), axis=1))
        if bad.size:
            raise DeviceError(f"{where}: configuration {int(bad[0])} contains NaN or inf")
        if space is not None:
            if Q.shape[1] != space.nq:
                raise DeviceError(
                    f"{where}: configurations have {Q.shape[1]} values but this problem's have "
                    f"{space.nq} (a log recorded on another problem?)"
                )
            for b in space.blocks:
                if b.kind in ("so3", "so2"):
                    norms = np.linalg.norm(Q[:, b.iq : b.iq + b.nq], axis=1)
                    off = np.flatnonzero(np.abs(norms - 1.0) > 1e-3)
                    if off.size:
                        raise DeviceError(
                            f"{where}: configuration {int(off[0])} has a rotation of norm "
                            f"{norms[off[0]]:.6g} (coordinates {b.iq}..{b.iq + b.nq - 1}), not 1 "
                            "(a log recorded on another problem?)"
                        )
        return t.copy(), Q.copy()

    # -- constructors and files ------------------------------------------------------------
    @classmethod
    def from_arrays(
        cls, t: np.ndarray, Q: np.ndarray, space: ConfigurationSpace | None = None
    ) -> ReplayDevice:
        """Replay arrays (e.g. ``device.history.arrays()`` of a finished run)."""
        return cls(t, Q, space, source="replay arrays")

    @classmethod
    def from_npz(
        cls, file: str | Path | IO[bytes], space: ConfigurationSpace | None = None
    ) -> ReplayDevice:
        """Replay an ``.npz`` archive holding arrays ``t`` and ``q``.

        Raises :class:`DeviceError` for a missing, truncated or malformed file.
        """
        where = str(file) if isinstance(file, (str, Path)) else "replay file"
        try:
            data = np.load(file, allow_pickle=False)
            if not isinstance(data, np.lib.npyio.NpzFile):
                raise DeviceError(f"{where}: not an .npz archive with arrays t and q")
            with data:
                missing = [k for k in ("t", "q") if k not in data.files]
                if missing:
                    raise DeviceError(
                        f"{where}: missing array(s) {', '.join(missing)}; it has "
                        f"{', '.join(data.files) or 'none'} (expected t and q)"
                    )
                t, Q = data["t"], data["q"]
        except DeviceError:
            raise
        except FileNotFoundError as exc:
            raise DeviceError(f"{where}: no such replay file") from exc
        except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
            raise DeviceError(f"{where}: cannot read the replay file (truncated?): {exc}") from exc
        return cls(t, Q, space, source=where)

    def save(self, file: str | Path | IO[bytes]) -> None:
        """Write the log as an ``.npz`` archive (arrays ``t`` and ``q``)."""
        np.savez(file, t=self.times, q=self.configurations)

    # -- Device ----------------------------------------------------------------------------
    @property
    def duration(self) -> float:
        """Time of the last recorded sample, s."""
        return float(self.times[-1])

    def __len__(self) -> int:
        return len(self.times)

    def finished(self, t: float) -> bool:
        """Whether every recorded sample is at or before ``t``."""
        return t >= self.times[-1]

    def start(self) -> None:
        """Rewind to the beginning."""
        self._last = -1

    def read(self, t: float) -> DeviceSample | None:
        """The latest recorded sample at or before ``t``, ``None`` if none or not new."""
        k = int(np.searchsorted(self.times, t, side="right")) - 1
        if k < 0 or k == self._last:
            return None
        if k < self._last:  # the caller went back in time: nothing new for it
            return None
        self._last = k
        return DeviceSample(float(self.times[k]), self.configurations[k].copy())
