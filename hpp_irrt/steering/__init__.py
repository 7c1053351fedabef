"""Steering methods and the paths they make (HPP's ``SteeringMethod`` → ``Path``)."""

from .path import Path
from .straight import SteeringMethod, StraightSteering

__all__ = ["Path", "SteeringMethod", "StraightSteering"]
