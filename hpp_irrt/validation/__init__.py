"""Validation: configurations (bounds, collisions) and local paths (longest valid prefix)."""

from .base import EdgeResults, PathValidation
from .collision import CollisionChecker
from .continuous import ContinuousOptions, ContinuousPathValidation
from .discretized import DiscretizedPathValidation, certified_margin

__all__ = [
    "CollisionChecker",
    "ContinuousOptions",
    "ContinuousPathValidation",
    "DiscretizedPathValidation",
    "EdgeResults",
    "PathValidation",
    "certified_margin",
]
