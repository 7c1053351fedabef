"""Interaction devices (work in progress)."""

from .base import Device, DeviceHistory, DeviceSample
from .errors import DeviceDisconnected, DeviceError, DeviceUnavailable

__all__ = [
    "Device",
    "DeviceDisconnected",
    "DeviceError",
    "DeviceHistory",
    "DeviceSample",
    "DeviceUnavailable",
]
