"""Errors of the steering methods."""

from __future__ import annotations

from ..errors import HppIrrtError


class SteeringError(HppIrrtError):
    """Two configurations that a steering method cannot join (and says why)."""
