"""A simulated operator: follows a guide path with minimum-jerk motion, tremor and straying.

The user's configuration at device time ``t`` (s) is::

    q(t) = clamp( g(t) ⊕ [ c(t) + e(t)·s(t) + r(t) ] )

all terms tangent vectors at the nominal point ``g(t)`` (problem units for translations,
radians for rotations), ``⊕`` the configuration space's ``integrate`` and ``clamp`` bringing
the vector coordinates back inside the bounds (a hand stays in its workspace).

Units: a :class:`Dexterity` gives its lengths in units of the problem's interaction scale
``s`` (:mod:`hpp_irrt.scale`): a speed of 0.15 is 0.15·s per second. The user multiplies them
by ``problem_scale`` (``make_device`` passes ``problem.scale``), so that the same problem in
centimetres gives the same timeline, positions / s equal at equal times. Times (dwell, delays,
frequencies) and the compliance rate are not scaled.

Nominal motion g(t) — minimum jerk (Flash & Hogan, J. Neurosci. 5, 1985)
    Waypoint to waypoint along the geodesic of each segment, ``g = interpolate(wᵢ, wᵢ₊₁,
    σ(τ))`` with ``σ(τ) = 10τ³ − 15τ⁴ + 6τ⁵`` and ``τ = (t − tᵢ)/Tᵢ`` ∈ [0, 1]: zero velocity
    and acceleration at both ends, peak speed 1.875× the mean. The duration of segment i
    is ``Tᵢ = dᵢ / v``, ``dᵢ`` its metric length and ``v = speed·s`` the dexterity's mean
    speed (problem units of the metric per second). The user holds the first waypoint for
    ``start_delay`` s, dwells ``dwell`` s at each intermediate waypoint, and holds the last
    one after :attr:`SimulatedUser.duration`.

Tremor r(t) — physiological tremor, 8–12 Hz
    On each tangent coordinate, a sum of :data:`TREMOR_COMPONENTS` sinusoids with
    frequencies uniform in [8, 12] Hz and uniform random phases. Amplitudes are chosen so
    that the RMS over time of the *metric* norm ``‖W·r‖`` equals the dexterity's
    ``tremor·s``; rotational coordinates are divided by the rotation weight ``w`` (units/rad).
    About 0.2 mm RMS at the hand for an expert on a problem of scale 1 m. Tremor never stops,
    idle phases included.

Straying s(t) — path-following error, 0.05–0.5 Hz
    The same construction with :data:`STRAY_COMPONENTS` sinusoids per coordinate,
    frequencies log-uniform in [0.05, 0.5] Hz, RMS metric norm the dexterity's ``stray·s``:
    a novice wanders several per cent of the scale off the guide (and cuts through obstacles
    that the guide grazes), an expert a few thousandths. The envelope ``e(t)`` ∈ [0, 1]
    (a minimum-jerk ramp over at most 1 s) switches it on when the motion starts and off
    when it ends, so that the user holds the first and the last waypoints.

Compliance c(t) — a user who follows the planner's hint
    ``send_force(Fa)`` (a tangent vector at the user's configuration) makes the user yield
    along it, a hand pushed off its intended path by a haptic force::

        dc/dt = k·Fa(t) − c/τ

    ``k`` the compliance (1/s), ``τ`` the dexterity's ``recovery`` (s), ``Fa`` piecewise
    constant from the device time of the last ``read`` before it was received (so ``c`` is
    exact: ``c = kτFa + (c₀ − kτFa)·e^(−Δt/τ)``). Since ``Fa`` is recomputed from the user's
    configuration, the user settles ``kτ/(1 + kτ)`` of the way from the guide toward the
    nodes the planner points to, and returns to the guide within a few ``τ`` once the force
    goes — a person who feels the tree's pull but keeps showing the way (the presets: 1 s).
    With ``τ = inf`` (the default of a :class:`Dexterity` built directly) the offset is the
    plain integral ``dc/dt = k·Fa`` and stays: such a user converges to the tree and keeps
    that correction afterwards — held there while the tree is stuck. ``c`` is accumulated
    in the tangent space at the nominal point: exact for translations, first order in the
    offset rotation for rotations (body-frame ω at ``q`` vs at ``g``).

Waiting for the tree — a user who watches the roadmap
    A person guiding the planner sees the tree (or feels ``Fa`` pull harder) and does not
    run far ahead of it. The user's progress along the guide runs on a *guide clock*
    ``u(t)`` (``g`` and ``e`` are evaluated at ``u``, not ``t``) whose rate falls with the
    lead ``ℓ = ‖W·(Fa + c)‖``, the metric distance from the guide point (where the user
    means to be) to the centre of mass of the nearest nodes — ``Fa`` is measured from the
    hand, which the pull has moved by ``c`` toward the tree; measured from the hand, a
    compliant user (an expert settles 2/3 of the way to the nodes) would see a third of
    the real lead and run on far ahead of a stuck tree::

        du/dt = clip(2 − ℓ/ℓ_w, −1, 1),     ℓ_w = wait·s,   0 ≤ u ≤ end of the guide

    full speed while the tree is within ``ℓ_w``, stopped at ``2ℓ_w``, and going back along
    the guide beyond it (full speed back from ``3ℓ_w``): a user who sees the tree stuck
    behind goes back to show the way again from where it is, and hovers about ``2ℓ_w``
    ahead of it until it follows (the presets: ``wait = 0.1``). The rate is piecewise
    constant, set by each force received.

    A user who has hovered (``du/dt < ½``) for ``patience`` seconds backs off: full speed
    back along the guide until the lead is under ``ℓ_w`` (or the guide's start), then on
    again by the rule above. Hovering at ``2ℓ_w`` is an equilibrium — the user stops where
    the lead stops the clock, and a tree stuck at a narrow passage stays stuck, its
    guided samples all drawn around the same point. Showing the way again from the tree
    sweeps them along the guide between the two (the presets: ``patience = 3`` s; ``inf``,
    the default of a :class:`Dexterity` built directly, never backs off).

    ``wait = inf`` (the default of a :class:`Dexterity` built directly) never waits:
    ``u = t``. Without a planner (no force received) the user moves on the nominal
    timeline.

``read(t)`` is a pure function of ``t`` and of the forces received so far, all random
parameters being drawn once from a ``numpy.random.Generator`` seeded with ``seed``.
"""

from __future__ import annotations

import bisect
import logging
import math
from dataclasses import dataclass, replace

import numpy as np

from ..errors import ConfigurationError
from ..scale import USER_LENGTHS
from ..spaces.configuration_space import ConfigurationSpace
from .base import Device, DeviceSample, check_scale
from .errors import DeviceError

log = logging.getLogger(__name__)

#: Physiological tremor band (Hz).
TREMOR_BAND = (8.0, 12.0)
#: Frequency band of the straying deviation (Hz).
STRAY_BAND = (0.05, 0.5)
#: Sinusoids per tangent coordinate.
TREMOR_COMPONENTS = 3
STRAY_COMPONENTS = 4
#: Longest ramp (s) switching straying on and off.
STRAY_RAMP = 1.0


@dataclass(frozen=True)
class Dexterity:
    """How well a simulated user follows the guide, and how widely the planner samples
    around them. Lengths are in units of the problem's interaction scale ``s``
    (:mod:`hpp_irrt.scale`; 1 m on a metre-sized problem).

    Attributes:
        name: a label for reports.
        speed: mean speed along the guide, scales/s of the configuration metric.
        tremor: RMS metric amplitude of the 8–12 Hz tremor, scales.
        stray: RMS metric amplitude of the 0.05–0.5 Hz deviation from the guide, scales.
        compliance: default rate (1/s) at which the user drifts along the force received
            (0: ignores it).
        dwell: pause at each intermediate waypoint, s.
        sigma: σ⊥, spread of the planner's guided samples across ``Fr`` around this user,
            scales (:mod:`hpp_irrt.sampling`): the less precise the user, the wider the
            planner looks around them (SPEC §3, "σ scales with the user's dexterity").
        wait: the tree's lead ``ℓ_w`` (scales) beyond which the user slows down along the
            guide, stopping at twice it (see the module docstring); ``inf``: never waits.
        recovery: τ, time constant (s) of the return to the guide of a user pushed off it
            by the planner's force; ``inf``: the offset stays (module docstring).
        patience: seconds of hovering (waiting for the tree) after which the user backs off
            along the guide to show the way again (module docstring); ``inf``: never.
    """

    name: str = "custom"
    speed: float = 0.15
    tremor: float = 0.4e-3
    stray: float = 0.015
    compliance: float = 1.0
    dwell: float = 0.3
    sigma: float = 0.03
    wait: float = float("inf")
    recovery: float = float("inf")
    patience: float = float("inf")

    def __post_init__(self) -> None:
        unbounded = ("wait", "recovery", "patience")
        for key in ("speed", "sigma", *unbounded):
            value = getattr(self, key)
            if not (value > 0 and (np.isfinite(value) or key in unbounded)):
                raise DeviceError(f"dexterity {self.name!r}: {key} must be > 0, got {value}")
        for key in ("tremor", "stray", "compliance", "dwell"):
            value = getattr(self, key)
            if not (np.isfinite(value) and value >= 0):
                raise DeviceError(f"dexterity {self.name!r}: {key} must be >= 0, got {value}")

    @classmethod
    def preset(cls, name: str) -> Dexterity:
        """One of :data:`DEXTERITIES` by name (``novice``, ``medium``, ``expert``)."""
        try:
            return DEXTERITIES[name]
        except KeyError:
            raise DeviceError(
                f"unknown dexterity {name!r}; known: {', '.join(DEXTERITIES)}"
            ) from None

    def with_(self, **changes: float) -> Dexterity:
        """A copy with some fields changed (e.g. ``tremor=0`` for tests)."""
        return replace(self, **changes)

    def with_absolute(self, values: dict[str, float], scale: float) -> Dexterity:
        """A copy with some fields set from absolute values (problem units, as in a
        ``[guide]`` table): lengths and speeds are divided by the problem's ``scale``."""
        return replace(
            self, **{k: v / scale if k in USER_LENGTHS else v for k, v in values.items()}
        )


#: Preset dexterities (lengths in scales). A novice is slow, shaky, wanders several per cent
#: of the scale off the guide and gets a wide sampling spread; an expert is fast, follows
#: within a few thousandths (tremor ~0.2 mm RMS at a 1 m scale, NOTES.md) and gets a narrow
#: one. The spreads are about the user's straying, not the scale: a wide spread (they were
#: 0.15/0.10/0.07, 7× the medium user's straying) aims most extensions of a tree in a narrow
#: passage across its walls — measured on ``hole`` 0.24 (IRRT medium solved 4 of 8 in 60 s at
#: 0.10, 8 of 8 within 6.3 s at 0.03) and ``silencer_luggage`` (5 of 8, then 7 of 8 within
#: 34.4 s, the user's own pace). All watch the tree: they yield to its pull and return to
#: the guide within about a second (``recovery``), go back along the guide when the tree
#: lags more than ``2 × wait`` behind, and back off to show the way again after hovering
#: for ``patience`` seconds (:data:`WATCHING`).
WATCHING = {"wait": 0.1, "recovery": 1.0, "patience": 3.0}
DEXTERITIES: dict[str, Dexterity] = {
    "novice": Dexterity(
        "novice", 0.08, 8e-4, 0.04, compliance=0.5, dwell=0.6, sigma=0.045, **WATCHING
    ),
    "medium": Dexterity(
        "medium", 0.15, 4e-4, 0.015, compliance=1.0, dwell=0.3, sigma=0.03, **WATCHING
    ),
    "expert": Dexterity(
        "expert", 0.25, 2e-4, 0.004, compliance=2.0, dwell=0.15, sigma=0.02, **WATCHING
    ),
}


def minimum_jerk(tau: float) -> float:
    """``σ(τ) = 10τ³ − 15τ⁴ + 6τ⁵`` for τ clipped to [0, 1]."""
    tau = min(max(tau, 0.0), 1.0)
    return tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau))


class _Oscillator:
    """A sum of sinusoids per tangent coordinate with a given RMS metric norm."""

    def __init__(
        self,
        rng: np.random.Generator,
        weights: np.ndarray,
        rms: float,
        band: tuple[float, float],
        components: int,
        log_uniform: bool,
    ) -> None:
        nv = len(weights)
        if log_uniform:
            f = np.exp(rng.uniform(np.log(band[0]), np.log(band[1]), size=(nv, components)))
        else:
            f = rng.uniform(band[0], band[1], size=(nv, components))
        self.omega = 2.0 * np.pi * f  # rad/s
        self.phase = rng.uniform(0.0, 2.0 * np.pi, size=(nv, components))
        # RMS of a sum of K sinusoids of amplitude a with distinct frequencies: a·√(K/2);
        # over nv coordinates the RMS norm is a·√(nv·K/2).
        a = rms / np.sqrt(nv * components / 2.0) if nv else 0.0
        self.amplitude = a / weights  # metres, or radians for rotational coordinates
        self.active = rms > 0

    def __call__(self, t: float) -> np.ndarray:
        if not self.active:
            return np.zeros(len(self.amplitude))
        return self.amplitude * np.sin(self.omega * t + self.phase).sum(axis=1)


class SimulatedUser(Device):
    """A seeded, reproducible operator following a guide path (see the module docstring).

    Args:
        space: the configuration space.
        guide: waypoints, shape (N, nq), N ≥ 1; each within the bounds.
        dexterity: a preset name (``novice``, ``medium``, ``expert``) or a :class:`Dexterity`.
        seed: seed of the generator of the tremor and straying parameters.
        compliance: drift rate along the received force, 1/s (``None``: the dexterity's).
        start_delay: time holding the first waypoint before moving, s.
        problem_scale: the problem's interaction scale (problem units) the dexterity's lengths
            are multiplied by (:mod:`hpp_irrt.scale`).

    Attributes:
        speed, tremor_rms, stray_rms, wait_lead: the dexterity's in problem units
            (× ``problem_scale``).

    Raises:
        DeviceError: bad guide shape, waypoint out of bounds (naming it), unknown dexterity,
            negative compliance or start delay, a scale that is not > 0.
    """

    name = "simulated"
    in_process = False

    def __init__(
        self,
        space: ConfigurationSpace,
        guide: np.ndarray,
        dexterity: str | Dexterity = "medium",
        seed: int = 0,
        compliance: float | None = None,
        start_delay: float = 0.5,
        problem_scale: float = 1.0,
    ) -> None:
        super().__init__(space.nq)
        self.space = space
        if not isinstance(dexterity, Dexterity):
            dexterity = Dexterity.preset(dexterity)
        self.dexterity = dexterity
        self.problem_scale = check_scale(problem_scale)
        self.speed = dexterity.speed * self.problem_scale
        self.tremor_rms = dexterity.tremor * self.problem_scale
        self.stray_rms = dexterity.stray * self.problem_scale
        self.wait_lead = dexterity.wait * self.problem_scale
        self.compliance = float(self.dexterity.compliance if compliance is None else compliance)
        if not (np.isfinite(self.compliance) and self.compliance >= 0):
            raise DeviceError(f"compliance must be >= 0 (1/s), got {compliance}")
        if not (np.isfinite(start_delay) and start_delay >= 0):
            raise DeviceError(f"start_delay must be >= 0 s, got {start_delay}")
        self.has_force_output = self.compliance > 0 or np.isfinite(self.wait_lead)
        self.start_delay = float(start_delay)
        self.seed = seed
        self.waypoints = self._check_guide(guide)
        self._plan_timing()
        m = np.flatnonzero(space.vector_mask)
        self._bounded = (m, space.lower[m], space.upper[m])  # coordinates kept in bounds
        rng = np.random.default_rng(seed)
        weights = space.tangent_weights
        self._tremor = _Oscillator(
            rng, weights, self.tremor_rms, TREMOR_BAND, TREMOR_COMPONENTS, False
        )
        self._stray = _Oscillator(rng, weights, self.stray_rms, STRAY_BAND, STRAY_COMPONENTS, True)
        # forces as (device time from which they apply, force, offset then, guide clock
        # then, guide clock rate)
        self._force_t: list[float] = []
        self._force_f: list[np.ndarray] = []
        self._force_c: list[np.ndarray] = []
        self._force_u: list[float] = []
        self._force_rate: list[float] = []
        self._last_read: float | None = None
        self.forces_received = 0
        self.start()
        log.debug(
            "simulated %s user: %d waypoints, %.2f s, compliance %.2f/s",
            self.dexterity.name,
            len(self.waypoints),
            self.duration,
            self.compliance,
        )

    # -- construction ----------------------------------------------------------------------
    def _check_guide(self, guide: np.ndarray) -> np.ndarray:
        try:
            guide = np.asarray(guide, dtype=float)
        except (TypeError, ValueError) as exc:
            raise DeviceError(f"guide must be an array of waypoints: {exc}") from exc
        if guide.ndim != 2 or guide.shape[0] < 1 or guide.shape[1] != self.space.nq:
            raise DeviceError(
                f"guide must have shape (N >= 1, nq = {self.space.nq}), got {guide.shape}"
            )
        checked = []
        for i, q in enumerate(guide):
            try:
                checked.append(self.space.check(q, f"guide waypoint {i}"))
            except ConfigurationError as exc:
                raise DeviceError(str(exc)) from exc
        return np.array(checked)

    def _plan_timing(self) -> None:
        W = self.waypoints
        lengths = np.array([self.space.distance(W[i], W[i + 1]) for i in range(len(W) - 1)])
        self.segment_durations = lengths / self.speed
        starts = []
        t = self.start_delay
        for i, T in enumerate(self.segment_durations):
            starts.append(t)
            t += T
            if i < len(self.segment_durations) - 1:
                t += self.dexterity.dwell
        self.segment_starts = np.array(starts)
        # as lists: nominal() runs every tick of a 1 kHz loop, on one number
        self._starts, self._durations = starts, self.segment_durations.tolist()
        self._end = t
        motion = self._end - self.start_delay
        self._ramp = min(STRAY_RAMP, motion / 2.0)

    @property
    def duration(self) -> float:
        """Device time (s) at which the last waypoint is reached."""
        return self._end

    @property
    def waypoint_times(self) -> np.ndarray:
        """Device time (s) at which each waypoint is reached (the first: ``start_delay``)."""
        ends = self.segment_starts + self.segment_durations
        return np.concatenate([[self.start_delay], ends])

    # -- the model -------------------------------------------------------------------------
    def nominal(self, t: float) -> np.ndarray:
        """The minimum-jerk point ``g(t)`` on the guide (no tremor, straying or drift)."""
        W = self.waypoints
        if len(W) == 1 or t <= self.start_delay:
            return W[0].copy()
        if t >= self._end:
            return W[-1].copy()
        i = bisect.bisect_right(self._starts, t) - 1
        T = self._durations[i]
        tau = 1.0 if T <= 0 else (t - self._starts[i]) / T
        if tau >= 1.0:
            return W[i + 1].copy()  # dwelling
        return self.space.interpolate(W[i], W[i + 1], minimum_jerk(tau))

    def envelope(self, t: float) -> float:
        """``e(t)``: 0 before the motion and after it, 1 in between, minimum-jerk ramps."""
        if self._ramp <= 0:
            return 0.0
        rise = minimum_jerk((t - self.start_delay) / self._ramp)
        fall = minimum_jerk((self._end - t) / self._ramp)
        return min(rise, fall)

    def tremor(self, t: float) -> np.ndarray:
        """``r(t)``, tangent vector (problem units, rad)."""
        return self._tremor(t)

    def stray(self, t: float) -> np.ndarray:
        """``e(u(t))·s(t)``, tangent vector (problem units, rad)."""
        e = self.envelope(self.guide_time(t))
        return e * self._stray(t) if e > 0 else np.zeros(self.space.nv)

    def _segment(self, t: float) -> tuple[int, float]:
        """The force segment in effect at ``t`` and the time since it began."""
        k = max(bisect.bisect_right(self._force_t, t) - 1, 0)
        return k, max(t - self._force_t[k], 0.0)

    def drift(self, t: float) -> np.ndarray:
        """``c(t)``, the integrated compliance offset at device time ``t``."""
        k, dt = self._segment(t)
        tau = self.dexterity.recovery
        if not math.isfinite(tau):
            return self._force_c[k] + self.compliance * dt * self._force_f[k]
        settled = self.compliance * tau * self._force_f[k]  # where a constant force leads
        return settled + (self._force_c[k] - settled) * np.exp(-dt / tau)

    def guide_time(self, t: float) -> float:
        """``u(t)``, the guide clock: ``t`` for a user who never waits for the tree."""
        k, dt = self._segment(t)
        u = self._force_u[k] + self._force_rate[k] * dt
        return u if self._force_rate[k] >= 1.0 else min(max(u, 0.0), self._end)

    def lead(self, force: np.ndarray, drift: np.ndarray | None = None) -> float:
        """``ℓ = ‖W·(Fa + c)‖``, the user's lead over the tree from the guide point."""
        lead_vector = force if drift is None else force + drift
        return float(np.linalg.norm(self.space.tangent_weights * lead_vector))

    def pace(self, force: np.ndarray, drift: np.ndarray | None = None) -> float:
        """``du/dt`` under the force ``Fa`` received with the compliance offset ``c`` (the
        hand's pull toward the tree, default none): ``clip(2 − ‖W·(Fa + c)‖/ℓ_w, −1, 1)``."""
        if not np.isfinite(self.wait_lead):
            return 1.0
        return min(max(2.0 - self.lead(force, drift) / self.wait_lead, -1.0), 1.0)

    def _patient_pace(self, t: float, force: np.ndarray, drift: np.ndarray) -> float:
        """:meth:`pace`, or −1 while backing off after ``patience`` s of hovering."""
        rate = self.pace(force, drift)
        if not np.isfinite(self.dexterity.patience):
            return rate
        if self.backing:
            if rate < 1.0 and self.guide_time(t) > 0.0:  # lead still over ℓ_w
                return -1.0
            self.backing, self._hovering_since = False, None
            return rate
        if rate >= 0.5:
            self._hovering_since = None
        elif self._hovering_since is None:
            self._hovering_since = t
        elif t - self._hovering_since >= self.dexterity.patience:
            self.backing, self._hovering_since = True, None
            self.backoffs += 1
            return -1.0
        return rate

    def configuration_at(self, t: float) -> np.ndarray:
        """``q(t)`` — a pure function of ``t`` and the forces received so far."""
        offset = self.tremor(t) + self.stray(t)
        if self.compliance > 0:
            offset = offset + self.drift(t)
        q = self.space.integrate(self.nominal(self.guide_time(t)), offset)
        idx, lower, upper = self._bounded
        q[idx] = np.minimum(np.maximum(q[idx], lower), upper)  # np.clip, for less overhead
        return q

    # -- Device ----------------------------------------------------------------------------
    def start(self) -> None:
        """Start a run: forget the forces received and the last read (same user again)."""
        self._force_t = [0.0]
        self._force_f = [np.zeros(self.space.nv)]
        self._force_c = [np.zeros(self.space.nv)]
        self._force_u = [0.0]
        self._force_rate = [1.0]
        self._last_read = None
        self.forces_received = 0
        self.backing, self._hovering_since = False, None
        self.backoffs = 0

    def read(self, t: float) -> DeviceSample | None:
        """The user's configuration at ``t``; ``None`` if ``t`` is not after the last read."""
        t = float(t)
        if self._last_read is not None and t <= self._last_read:
            return None
        self._last_read = t
        return DeviceSample(t, self.configuration_at(t))

    def send_force(self, force: np.ndarray) -> None:
        """Receive ``Fa`` (tangent vector): drift along it, and pace the guide clock by it,
        from the last read's time on."""
        if self.compliance <= 0 and not np.isfinite(self.wait_lead):
            return
        f = np.asarray(force, dtype=float).ravel()
        if f.shape != (self.space.nv,):
            raise DeviceError(f"force must have {self.space.nv} values, got {f.size}")
        if not np.all(np.isfinite(f)):
            log.warning("simulated user: ignoring a non-finite force %s", f.tolist())
            return
        t = max(self._last_read or 0.0, self._force_t[-1])
        c = self.drift(t)  # zero for a user without compliance
        rate = self._patient_pace(t, f, c)
        if t == self._force_t[-1]:
            self._force_f[-1] = f  # replaces a force that never acted
            self._force_rate[-1] = rate
        else:
            self._force_c.append(c)
            self._force_u.append(min(self.guide_time(t), self._end))
            self._force_t.append(t)
            self._force_f.append(f)
            self._force_rate.append(rate)
        self.forces_received += 1
