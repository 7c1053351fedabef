"""Validation: configurations (bounds, collisions) and local paths (longest valid prefix)."""

from .collision import CollisionChecker
from .discretized import DiscretizedPathValidation, certified_margin

__all__ = ["CollisionChecker", "DiscretizedPathValidation", "certified_margin"]
