"""The problem's interaction scale: the length in which a person's pace is measured (SPEC §3).

Everything a person does at a human pace is relative to the problem's size, so that a problem
in centimetres behaves as the same problem in metres: a simulated user's speed, tremor and
straying, the planner's sampling spread σ⊥ around the user, the force's goal distance ε_d,
the speeds of keyboards, gamepads and SpaceMice, the haptic arm's workspace, and the device
loop's thresholds (idle speed, largest jump, bounds margin).

The scale
    ``scale = √(2r · D)`` (problem units), the geometric mean of the robot's size — its
    diameter, ``r`` the radius of its bounding sphere about the root (horizontal for planar
    roots, :attr:`~hpp_irrt.problem.Problem.radius`) — and the workspace's size, ``D`` the
    diagonal of the bounds of the root translation (3-D for a free flyer, 2-D for planar
    roots).

    - It is homogeneous of degree 1: every length of a problem ×k gives a scale ×k, so a
      simulated user follows the guide of the copy with the same timeline in normalised units
      (positions / scale equal at equal times).
    - A person's pace depends on the space they see (crossing the workspace) and on the object
      they handle (a large part in a tight scene is moved with care, a small one in a large
      room quickly); either length alone misleads — generous bounds drawn around a small part,
      or a tiny robot in a large scene. The geometric mean weighs both equally on a log scale:
      bounds drawn 4× too large change the pace only 2×.
    - With the diameter (not the radius), metre-sized problems have a scale near one metre —
      hole 1.09 m, silencer 1.61 m, apartment 2.73 m — and the relative defaults below, which
      are the former absolute values, keep them close to how they behaved.

Relative defaults (× scale; angles, times, rates in 1/s and forces in N are not scaled)
    ==========================================  ==============================  ===========
    quantity                                    where                           default
    ==========================================  ==============================  ===========
    simulated user speed (novice/medium/expert) ``Dexterity.speed``             0.08/0.15/0.25 /s
    tremor RMS                                  ``Dexterity.tremor``            8/4/2 ×10⁻⁴
    straying RMS                                ``Dexterity.stray``             0.04/0.015/0.004
    sampling spread σ⊥ around the user          ``Dexterity.sigma``             0.045/0.03/0.02
    tree lead the user waits at (stops at 2×)   ``Dexterity.wait``              0.1
    goal distance ε_d of the label weights      ``ForceOptions.at_scale``       0.05
    keyboard, gamepad, SpaceMouse x/y/z speeds  ``*Options.speeds``             0.2 /s
    haptic workspace (scene per handle metre)   ``HapticOptions.scale``         1.0 /m
    haptic saturation distance ε                ``HapticOptions``               0.05
    device loop idle speed                      ``DeviceLoopOptions``           0.02 /s
    device loop largest jump, bounds margin     ``DeviceLoopOptions``           0.5, 0.5
    ==========================================  ==============================  ===========

Overrides
    A problem file's ``[guide]`` table may set the scale itself and absolute values (problem
    units) of the simulated user (:class:`GuideOptions`); device and device-loop options given
    explicitly are absolute values in the problem's units.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .errors import ProblemError

#: Names of the simulated-user levels a ``[guide]`` table may have a sub-table for (the
#: presets of :data:`hpp_irrt.devices.DEXTERITIES`).
LEVELS = ("novice", "medium", "expert")

#: Simulated-user quantities a ``[guide]`` table may override, and what they are.
USER_SETTINGS: dict[str, str] = {
    "speed": "mean speed along the guide, problem units/s (> 0)",
    "tremor": "RMS of the 8-12 Hz tremor, problem units (>= 0)",
    "stray": "RMS of the slow deviation from the guide, problem units (>= 0)",
    "sigma": "spread sigma_perp of the planner's samples around the user, problem units (> 0)",
    "dwell": "pause at each intermediate waypoint, s (>= 0)",
    "compliance": "rate of drift along the planner's force, 1/s (>= 0)",
    "recovery": "time constant of the return to the guide once a force stops, s (> 0)",
    "wait": "the tree's lead beyond which the user slows down to wait for it, problem units (> 0)",
    "patience": "time the user waits for a stuck tree before backing off to show the way, s (> 0)",
}

#: Of those, the ones measured in problem units (divided by the scale to be relative).
USER_LENGTHS = ("speed", "tremor", "stray", "sigma", "wait")

_POSITIVE = ("speed", "sigma", "wait", "recovery", "patience")


def problem_scale(radius: float, lower: np.ndarray, upper: np.ndarray) -> float:
    """``√(2r · D)``: the geometric mean of the robot's diameter and the bounds' diagonal.

    Args:
        radius: the robot's radius (its bounding sphere about the root), problem units.
        lower, upper: bounds of the root translation.

    A robot of no size (no geometry) counts as a thousandth of the diagonal.
    """
    diagonal = float(np.linalg.norm(np.asarray(upper, float) - np.asarray(lower, float)))
    size = max(2.0 * float(radius), 1e-3 * diagonal)
    return float(np.sqrt(size * diagonal))


@dataclass(frozen=True)
class GuideOptions:
    """The settings of a problem file's ``[guide]`` table besides its waypoints::

        [guide]
        waypoints = [...]
        scale = 30.0          # the interaction scale, problem units (default: problem_scale)
        speed = 4.0           # absolute values for every simulated-user level ...
        [guide.novice]        # ... or for one level (over the values for every level)
        speed = 2.0

    Attributes:
        scale: the interaction scale (problem units); ``None``: :func:`problem_scale`.
        user: absolute overrides (:data:`USER_SETTINGS`) for every level.
        levels: absolute overrides per level name (:data:`LEVELS`).
    """

    scale: float | None = None
    user: Mapping[str, float] = field(default_factory=dict)
    levels: Mapping[str, Mapping[str, float]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.scale is not None and not (np.isfinite(self.scale) and self.scale > 0):
            raise ProblemError(
                f"the interaction scale must be > 0 (problem units), got {self.scale}"
            )

    def overrides(self, level: str) -> dict[str, float]:
        """The absolute overrides for a simulated user of ``level``."""
        return {**self.user, **self.levels.get(level, {})}

    @classmethod
    def from_table(cls, table: Mapping[str, Any], where: str) -> GuideOptions:
        """Read a ``[guide]`` table (its ``waypoints`` ignored); ``where`` names it in errors.

        Raises:
            ProblemError: an unknown key or level, a value that is not a number, or out of range.
        """
        known = ("waypoints", "scale", *USER_SETTINGS, *LEVELS)
        scale = None
        user: dict[str, float] = {}
        levels: dict[str, dict[str, float]] = {}
        for key, value in table.items():
            if key == "waypoints":
                continue
            if key == "scale":
                scale = _number(value, f"{where} scale", "the interaction scale, problem units")
                if scale <= 0:
                    raise ProblemError(f"{where} scale must be > 0 (problem units), got {value!r}")
            elif key in USER_SETTINGS:
                user[key] = _setting(key, value, where)
            elif key in LEVELS:
                if not isinstance(value, Mapping):
                    raise ProblemError(
                        f"{where}.{key} must be a table of simulated-user settings "
                        f"({', '.join(USER_SETTINGS)}), got {value!r}"
                    )
                levels[key] = {}
                for name, v in value.items():
                    if name not in USER_SETTINGS:
                        known_settings = ", ".join(USER_SETTINGS)
                        raise ProblemError(
                            f"{where}.{key}: unknown key {name!r}; known: {known_settings}"
                        )
                    levels[key][name] = _setting(name, v, f"{where}.{key}")
            else:
                raise ProblemError(f"{where}: unknown key {key!r}; known: {', '.join(known)}")
        return cls(scale, user, levels)


def _number(value: Any, where: str, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not np.isfinite(value):
        raise ProblemError(f"{where} must be a finite number ({what}), got {value!r}")
    return float(value)


def _setting(key: str, value: Any, where: str) -> float:
    """A checked simulated-user setting (:data:`USER_SETTINGS`)."""
    v = _number(value, f"{where} {key}", USER_SETTINGS[key])
    if v < 0 or (key in _POSITIVE and v == 0):
        raise ProblemError(f"{where} {key}: {USER_SETTINGS[key]}, got {value!r}")
    return v
