"""Steering methods and the paths they make (HPP's ``SteeringMethod`` → ``Path``).

:class:`SteeringMethod` (:mod:`.base`) returns :class:`LocalPaths` (:mod:`.local_path`):
straight geodesics (:mod:`.straight`) or curvature-bounded Bézier curves for a walking
character (:mod:`.bezier`). A :class:`Path` (:mod:`.path`) is a sequence of local paths.
"""

from __future__ import annotations

from typing import Any

from ..errors import ProblemError
from ..spaces.configuration_space import ConfigurationSpace
from .base import ReversedSteering, SteeringMethod
from .bezier import BezierOptions, BezierPaths, BezierSteering
from .errors import SteeringError
from .local_path import LocalPaths
from .path import Path
from .straight import StraightPaths, StraightSteering


def make_steering(space: ConfigurationSpace, spec: dict[str, Any]) -> SteeringMethod:
    """A steering method from its description (``{"kind": "bezier", "max_curvature": 2}``)."""
    spec = dict(spec)
    kind = spec.pop("kind", "straight")
    if kind == "straight":
        if spec:
            raise ProblemError(f"straight steering takes no options, got {sorted(spec)}")
        return StraightSteering(space)
    if kind == "bezier":
        try:
            options = BezierOptions(**spec)
        except TypeError as exc:
            raise ProblemError(f"bezier steering: {exc}") from exc
        return BezierSteering(space, options)
    raise ProblemError(f"unknown steering method {kind!r}; known: straight, bezier")


__all__ = [
    "BezierOptions",
    "BezierPaths",
    "BezierSteering",
    "LocalPaths",
    "Path",
    "ReversedSteering",
    "SteeringError",
    "SteeringMethod",
    "StraightPaths",
    "StraightSteering",
    "make_steering",
]
