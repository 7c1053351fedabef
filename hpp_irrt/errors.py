"""Exceptions of hpp-irrt.

Every error raised on bad input names what was wrong: the file, the joint, the key or the
value, so that a user can fix it without reading our source. Subpackages (``devices``,
``locomotion``, ``planners``) derive their own exceptions from these.
"""

from __future__ import annotations


class HppIrrtError(Exception):
    """Base class of every error raised by hpp-irrt."""


class ModelError(HppIrrtError):
    """A robot or scene model cannot be built (malformed URDF, missing mesh, bad joint)."""


class ProblemError(HppIrrtError):
    """A problem definition is invalid (missing key, wrong dimension, bad bounds)."""


class ConfigurationError(HppIrrtError):
    """A configuration is invalid: wrong size, NaN, out of bounds or in collision."""


class PlanningError(HppIrrtError):
    """A planner was misused (bad option, time limit <= 0, solve before setup)."""
