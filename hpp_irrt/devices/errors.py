"""Exceptions of the interaction devices."""

from __future__ import annotations

import importlib
from types import ModuleType

from ..errors import HppIrrtError


class DeviceError(HppIrrtError):
    """A device cannot be used (missing driver or library, wrong dimension, bad option)."""


class DeviceUnavailable(DeviceError):
    """The hardware or the library it needs is missing (says which, and how to install it)."""


class DeviceDisconnected(DeviceError):
    """The device stopped answering during a run (unplugged, closed tab, killed driver)."""


def import_optional(name: str, what: str, install_hint: str) -> ModuleType:
    """Import the optional library ``name`` that ``what`` needs, or say how to install it."""
    try:
        return importlib.import_module(name)
    except ImportError as exc:
        raise DeviceUnavailable(
            f"{what} needs {name}, which is not installed: {install_hint}"
        ) from exc
