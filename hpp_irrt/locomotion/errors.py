"""Exceptions of the locomotion animation stack.

All derive from :class:`hpp_irrt.errors.HppIrrtError` so that a caller can catch every
hpp-irrt failure at once; each message names the offending value.
"""

from __future__ import annotations

from ..errors import ConfigurationError, HppIrrtError, ModelError


class LocomotionError(HppIrrtError):
    """Base class of the errors raised by :mod:`hpp_irrt.locomotion`."""


class HumanModelError(LocomotionError, ModelError):
    """The ``human`` model cannot be loaded (missing or unreadable URDF, missing joint)."""


class RootPathError(LocomotionError, ConfigurationError):
    """A root path cannot be animated: NaN, a jump, too few configurations, wrong shape,
    a non-planar root joint, or zero length."""


class GaitLibraryError(LocomotionError):
    """A gait sample library is inconsistent (no sample, duplicate controls, bad arrays)."""


class TrajectoryError(LocomotionError):
    """TOPPRA found no time parametrisation of the root path under the given limits."""
