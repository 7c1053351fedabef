"""Gait sample library: walking cycles at points of the control space ``(v, ω, v_l)``.

A :class:`GaitSample` is one gait cycle at a constant control: the period ``T`` (s), the
duty factor ``β``, the joint angles of all 36 revolute joints and the pelvis offset in the
body frame over the phase (``K`` points, ``φ_k = k/K``, right heel strike at ``φ = 0``), the
foot contacts over the phase, the foot placement and rocker parameters, the root
displacement per cycle ``(dx, dy, dθ)`` (body frame at ``φ = 0``), and the largest foot slip
measured over its stance phases.

Samples come from a pluggable :class:`GaitSampleSource`. The default
:class:`ProceduralGaitSource` builds them on a regular grid with the Boulic-style model of
:mod:`hpp_irrt.locomotion.gait_model`, legs by inverse kinematics so the stance feet do not
slide; a motion-capture source would implement the same protocol (``name``,
``fingerprint()``, ``samples(human)``, ``limits()``), its samples then placed anywhere in
the control space (scattered interpolation).

The library is built once and cached in ``hpp_irrt.resources.cache_dir()`` as
``gait-library-<fingerprint>.npz``; the fingerprint hashes the library format, the source's
parameters and generator code, and the ``human.urdf`` text, so any change rebuilds it.
A cache that cannot be read is rebuilt with a warning.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import tempfile
import time
import zipfile
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Protocol

import numpy as np

from .. import resources
from .control_space import GridInterpolator, ScatteredInterpolator, make_interpolator
from .errors import GaitLibraryError
from .gait_model import GaitCycle, GaitModelParameters, ProceduralGait
from .human import HumanModel
from .ik import LegIK
from .metrics import stance_slip
from .root_path import integrate_twist
from .synthesis import (
    FootPlan,
    GaitFrames,
    foot_targets,
    pelvis_height_bound,
    pelvis_poses,
    plan_footsteps,
    synthesize,
)
from .trajectory import LocomotionLimits

log = logging.getLogger(__name__)

#: Version of the cache file layout and of the sample generator; bump to invalidate caches.
LIBRARY_FORMAT = 1


@dataclass
class GaitSample:
    """One gait cycle at a constant control (arrays over ``K`` phase points)."""

    control: np.ndarray  # (3,) v (m/s), ω (rad/s), v_l (m/s)
    period: float  # s
    duty: float  # stance fraction of each foot
    joints: np.ndarray  # (K, 36) rad, model order of the revolute joints
    pelvis: np.ndarray  # (K, 6) pelvis offset (dx, dy, z, rx, ry, rz) in the body frame
    contacts: np.ndarray  # (K, 2) bool, left and right foot on the floor
    foot_offset: np.ndarray  # (2, 3) mid-stance anchor (dx, dy, dψ) in the body frame
    heel_strike_pitch: float  # rad
    toe_off_pitch: float  # rad
    swing_lift: float  # m
    displacement: np.ndarray  # (3,) root (dx, dy, dθ) per cycle, body frame at φ = 0
    max_slip: float = 0.0  # m, largest stance-foot slip over the cycle
    source: str = "procedural"

    @property
    def phases(self) -> np.ndarray:
        return np.arange(self.joints.shape[0]) / self.joints.shape[0]


@dataclass(frozen=True)
class ControlGrid:
    """Grid of sample controls: forward speeds (m/s), turning rates (rad/s), lateral speeds
    (m/s). The default spans backward walking to brisk walking, turns of radius ≥ 1 m at
    1 m/s and side steps; it includes standing still (0, 0, 0)."""

    forward: tuple[float, ...] = (-0.5, -0.25, 0.0, 0.5, 1.0, 1.5)
    turning: tuple[float, ...] = (-1.0, -0.5, 0.0, 0.5, 1.0)
    lateral: tuple[float, ...] = (-0.3, 0.0, 0.3)

    def controls(self) -> np.ndarray:
        g = np.meshgrid(self.forward, self.turning, self.lateral, indexing="ij")
        return np.stack([a.reshape(-1) for a in g], axis=-1)


class GaitSampleSource(Protocol):
    """Where gait samples come from (procedural model, motion-capture clips, ...)."""

    name: str

    def fingerprint(self) -> str:
        """A string that changes whenever the samples would change."""
        ...

    def samples(self, human: HumanModel) -> list[GaitSample]:
        """All samples of the library."""
        ...

    def limits(self) -> LocomotionLimits:
        """Speed and acceleration limits of the root that the samples support."""
        ...


@dataclass(frozen=True)
class ProceduralGaitSource:
    """Samples from the Boulic-style procedural model on a regular grid.

    ``phase_points`` (K) phase samples per cycle; ``warmup_cycles`` cycles solved before the
    stored one (leg IK warm start)."""

    grid: ControlGrid = field(default_factory=ControlGrid)
    params: GaitModelParameters = field(default_factory=GaitModelParameters)
    phase_points: int = 64
    warmup_cycles: int = 1
    name: str = "procedural"

    def fingerprint(self) -> str:
        return json.dumps(
            {
                "grid": asdict(self.grid),
                "params": asdict(self.params),
                "K": self.phase_points,
                "warmup": self.warmup_cycles,
                "code": _generator_code_hash(),
            },
            sort_keys=True,
        )

    def limits(self) -> LocomotionLimits:
        g, p = self.grid, self.params
        return LocomotionLimits(
            forward_speed=max(g.forward),
            backward_speed=max(0.0, -min(g.forward)),
            lateral_speed=min(abs(min(g.lateral)), abs(max(g.lateral))),
            angular_speed=min(abs(min(g.turning)), abs(max(g.turning))),
            forward_acceleration=p.forward_acceleration,
            lateral_acceleration=p.lateral_acceleration,
            angular_acceleration=p.angular_acceleration,
            centripetal_acceleration=p.centripetal_acceleration,
        )

    def samples(self, human: HumanModel) -> list[GaitSample]:
        gait = ProceduralGait(human, self.params)
        ik = LegIK(human)
        return [
            build_procedural_sample(human, gait, ik, c, self.phase_points, self.warmup_cycles)
            for c in self.grid.controls()
        ]


def _generator_code_hash() -> str:
    """Hash of the source of the modules that generate procedural samples, so that a change
    of the generator invalidates cached libraries."""
    from . import gait_model, human, ik, synthesis

    h = hashlib.sha256()
    for mod in (gait_model, human, ik, synthesis):
        h.update(Path(mod.__file__).read_bytes())
    h.update(Path(__file__).read_bytes())
    return h.hexdigest()


def cycle_frames(
    gait: ProceduralGait, cycle: GaitCycle, phase: np.ndarray, z0: float = 0.0
) -> GaitFrames:
    """Per-frame gait quantities of a constant-control cycle at the given phases."""
    n = phase.size
    pelvis = gait.pelvis(cycle, phase)
    pelvis[:, 2] += z0
    return GaitFrames(
        phase=phase,
        duty=np.full(n, cycle.duty),
        pelvis=pelvis,
        joints=gait.joints(cycle, phase),
        foot_offset=np.broadcast_to(cycle.foot_offset, (n, 2, 3)).copy(),
        heel_strike_pitch=np.full(n, cycle.heel_strike_pitch),
        toe_off_pitch=np.full(n, cycle.toe_off_pitch),
        swing_lift=np.full(n, cycle.swing_lift),
    )


def periodic_height(bound: np.ndarray, phase: np.ndarray, harmonics: int) -> np.ndarray:
    """The pelvis height of a constant-control cycle: the reach bound over one cycle
    (frames at ``phase ∈ [0, 1)``), low-passed to its first ``harmonics`` Fourier harmonics
    (per cycle), then lowered until it is below the bound everywhere; repeated periodically
    over all ``phase``. The pelvis rides as high as the legs allow, smoothly."""
    one = (phase >= 0.0) & (phase < 1.0)
    b = bound[one]
    spec = np.fft.rfft(b)
    spec[harmonics + 1 :] = 0.0
    z = np.fft.irfft(spec, n=b.size)
    z -= max(0.0, float(np.max(z - b)))
    k = np.round((phase - np.floor(phase)) * b.size).astype(int) % b.size
    out = z[k]
    return out - max(0.0, float(np.max(out - bound)))


def build_procedural_sample(
    human: HumanModel,
    gait: ProceduralGait,
    ik: LegIK,
    control: np.ndarray,
    phase_points: int = 64,
    warmup_cycles: int = 1,
) -> GaitSample:
    """One sample: the cycle at ``control`` with the pelvis as high as the feet allow.

    The body moves with the constant twist ``(v, v_l, ω)``; frames are placed exactly at the
    phases ``k/K`` so the stored cycle needs no resampling. Frames cover
    ``[−2 − warmup, 3]`` cycles so every stance of the solved cycles has its anchor."""
    cycle = gait.cycle(control)
    k_pts = phase_points
    start = -(2 + warmup_cycles)
    phase = np.arange(start * k_pts, 3 * k_pts) / k_pts
    times = phase * cycle.period
    twist = np.array([control[0], control[2], control[1]])  # SE(2) tangent (v_x, v_y, ω)
    body = integrate_twist(np.zeros(3), twist, times)
    frames = cycle_frames(gait, cycle, phase)
    plan = plan_footsteps(times, body, frames)
    _, foot_pos = foot_targets(plan, frames, human.foot)
    r_pel, t_pel = pelvis_poses(body, frames.pelvis)
    bound = pelvis_height_bound(
        human, r_pel, t_pel, foot_pos, gait.params.reach_margin, plan.stance
    )
    frames.pelvis[:, 2] = periodic_height(bound, phase, gait.params.height_harmonics)
    solve = np.where((phase >= -warmup_cycles) & (phase < 1.0))[0]
    sub = GaitFrames(*(getattr(frames, f)[solve] for f in GaitFrames.__dataclass_fields__))
    sub_plan = FootPlan(
        plan.stance[solve],
        plan.index[solve],
        plan.progress[solve],
        plan.first,
        plan.anchors,
        plan.touchdown,
        plan.liftoff,
    )
    res = synthesize(
        human,
        ik,
        times[solve],
        body[solve],
        sub,
        sub_plan,
        gait.params.reach_margin,
        limit_height=False,
    )
    last = slice(solve.size - k_pts, solve.size)
    q = res.q[last]
    slips = [s.slip for s in stance_slip(human, res.q, sub_plan.stance)]
    return GaitSample(
        control=np.asarray(control, dtype=float).copy(),
        period=cycle.period,
        duty=cycle.duty,
        joints=q[:, human.actuated_q].copy(),
        pelvis=sub.pelvis[last].copy(),
        contacts=sub_plan.stance[last].copy(),
        foot_offset=cycle.foot_offset.copy(),
        heel_strike_pitch=cycle.heel_strike_pitch,
        toe_off_pitch=cycle.toe_off_pitch,
        swing_lift=cycle.swing_lift,
        displacement=body[np.searchsorted(phase, 1.0)] - body[np.searchsorted(phase, 0.0)],
        max_slip=float(max(slips)) if len(slips) else 0.0,
        source="procedural",
    )


class GaitLibrary:
    """The samples, stacked for blending, with their interpolator and root limits."""

    _ARRAYS = ("joints", "pelvis", "contacts", "foot_offset", "displacement")
    _SCALARS = ("period", "duty", "heel_strike_pitch", "toe_off_pitch", "swing_lift", "max_slip")

    def __init__(
        self,
        samples: list[GaitSample],
        limits: LocomotionLimits | None = None,
        fingerprint: str = "",
        source: str = "",
    ) -> None:
        if not samples:
            raise GaitLibraryError("a gait library needs at least one sample")
        k = {s.joints.shape[0] for s in samples}
        if len(k) != 1:
            raise GaitLibraryError(f"gait samples have different phase resolutions {sorted(k)}")
        self.samples = samples
        self.fingerprint = fingerprint
        self.source = source
        self.controls = np.array([s.control for s in samples])
        for name in self._ARRAYS:
            setattr(self, name, np.array([getattr(s, name) for s in samples]))
        for name in self._SCALARS:
            setattr(self, name, np.array([getattr(s, name) for s in samples], dtype=float))
        for name in ("joints", "pelvis"):
            if not np.isfinite(getattr(self, name)).all():
                raise GaitLibraryError(f"gait library has non-finite {name}")
        self.interpolator: GridInterpolator | ScatteredInterpolator = make_interpolator(
            self.controls
        )
        self.limits = limits if limits is not None else self._range_limits()

    @property
    def phase_points(self) -> int:
        return int(self.joints.shape[1])

    def _range_limits(self) -> LocomotionLimits:
        lo, hi = self.controls.min(axis=0), self.controls.max(axis=0)
        return LocomotionLimits(
            forward_speed=float(hi[0]),
            backward_speed=float(max(0.0, -lo[0])),
            angular_speed=float(min(-lo[1], hi[1])),
            lateral_speed=float(min(-lo[2], hi[2])),
        )

    def sample_at(self, control: np.ndarray) -> GaitSample:
        """The sample whose control equals ``control`` (KeyError-like GaitLibraryError)."""
        d = np.linalg.norm(self.controls - np.asarray(control, dtype=float), axis=1)
        i = int(np.argmin(d))
        if d[i] > 1e-9:
            raise GaitLibraryError(f"no gait sample at control {list(control)}")
        return self.samples[i]

    # ------------------------------------------------------------------ persistence
    def save(self, path: str | Path) -> None:
        """Write the library to ``path`` (``.npz``) atomically."""
        path = Path(path)
        arrays = {"controls": self.controls}
        for name in self._ARRAYS + self._SCALARS:
            arrays[name] = getattr(self, name)
        meta = {
            "format": LIBRARY_FORMAT,
            "fingerprint": self.fingerprint,
            "source": self.source,
            "limits": asdict(self.limits),
            "sources": [s.source for s in self.samples],
        }
        arrays["meta"] = np.array(json.dumps(meta))
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as fh:
                np.savez_compressed(fh, **arrays)
            os.replace(tmp, path)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise

    @classmethod
    def load(cls, path: str | Path) -> GaitLibrary:
        """Read a library written by :meth:`save`; raises :class:`GaitLibraryError` if the
        file is missing, truncated or inconsistent."""
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as z:
                meta = json.loads(str(z["meta"]))
                data = {k: z[k] for k in z.files if k != "meta"}
        except (
            OSError,
            ValueError,
            KeyError,
            EOFError,
            zipfile.BadZipFile,
            json.JSONDecodeError,
        ) as exc:
            raise GaitLibraryError(f"cannot read gait library {path}: {exc}") from exc
        if meta.get("format") != LIBRARY_FORMAT:
            raise GaitLibraryError(
                f"gait library {path} has format {meta.get('format')}, expected {LIBRARY_FORMAT}"
            )
        try:
            n = data["controls"].shape[0]
            sources = meta["sources"]
            samples = [
                GaitSample(
                    control=data["controls"][i],
                    period=float(data["period"][i]),
                    duty=float(data["duty"][i]),
                    joints=data["joints"][i],
                    pelvis=data["pelvis"][i],
                    contacts=data["contacts"][i].astype(bool),
                    foot_offset=data["foot_offset"][i],
                    heel_strike_pitch=float(data["heel_strike_pitch"][i]),
                    toe_off_pitch=float(data["toe_off_pitch"][i]),
                    swing_lift=float(data["swing_lift"][i]),
                    displacement=data["displacement"][i],
                    max_slip=float(data["max_slip"][i]),
                    source=str(sources[i]),
                )
                for i in range(n)
            ]
            limits = LocomotionLimits(**meta["limits"])
        except (KeyError, IndexError, TypeError, ValueError) as exc:
            raise GaitLibraryError(f"gait library {path} is inconsistent: {exc!r}") from exc
        return cls(
            samples,
            limits=limits,
            fingerprint=meta.get("fingerprint", ""),
            source=meta.get("source", ""),
        )

    @classmethod
    def build(
        cls, source: GaitSampleSource, human: HumanModel, fingerprint: str = ""
    ) -> GaitLibrary:
        start = time.perf_counter()
        samples = source.samples(human)
        lib = cls(samples, limits=source.limits(), fingerprint=fingerprint, source=source.name)
        log.info(
            "built gait library '%s': %d samples in %.1f s, max stance slip %.2f mm",
            source.name,
            len(samples),
            time.perf_counter() - start,
            1e3 * float(lib.max_slip.max()),
        )
        return lib


def library_fingerprint(source: GaitSampleSource, human: HumanModel) -> str:
    h = hashlib.sha256()
    h.update(f"format={LIBRARY_FORMAT}\n".encode())
    h.update(f"source={source.name}\n{source.fingerprint()}\n".encode())
    h.update(Path(human.urdf_path).read_bytes())
    return h.hexdigest()


def load_or_build(
    source: GaitSampleSource | None = None,
    human: HumanModel | None = None,
    cache: bool | str | Path = True,
    rebuild: bool = False,
) -> GaitLibrary:
    """The gait library of ``source`` (default: :class:`ProceduralGaitSource`), read from the
    cache when it is there and valid, built (and cached) otherwise.

    ``cache``: True for ``cache_dir()/gait-library-<fingerprint>.npz``, a path for another
    file, False not to cache. A cache file that cannot be read, or whose fingerprint does not
    match, is rebuilt and a warning logged.
    """
    source = source if source is not None else ProceduralGaitSource()
    human = human if human is not None else HumanModel()
    fp = library_fingerprint(source, human)
    if cache is False:
        return GaitLibrary.build(source, human, fp)
    path = resources.cache_dir() / f"gait-library-{fp[:16]}.npz" if cache is True else Path(cache)
    if path.exists() and not rebuild:
        try:
            lib = GaitLibrary.load(path)
            if lib.fingerprint == fp:
                log.debug("gait library loaded from %s", path)
                return lib
            log.warning(
                "gait library cache %s was built from other parameters: rebuilding it", path
            )
        except GaitLibraryError as exc:
            log.warning("gait library cache %s is corrupt (%s): rebuilding it", path, exc)
    lib = GaitLibrary.build(source, human, fp)
    try:
        lib.save(path)
        log.info("gait library cached at %s", path)
    except OSError as exc:
        log.warning("cannot write the gait library cache %s: %s", path, exc)
    return lib
