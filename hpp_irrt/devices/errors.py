"""Exceptions of the interaction devices."""

from __future__ import annotations

from ..errors import HppIrrtError


class DeviceError(HppIrrtError):
    """A device cannot be used (missing driver or library, wrong dimension, bad option)."""


class DeviceUnavailable(DeviceError):
    """The hardware or the library it needs is missing (says which, and how to install it)."""


class DeviceDisconnected(DeviceError):
    """The device stopped answering during a run (unplugged, closed tab, killed driver)."""
