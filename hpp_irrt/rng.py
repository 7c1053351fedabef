"""Seeded random generators: every object that draws numbers owns one (no global state)."""

from __future__ import annotations

from typing import Any

import numpy as np

from .errors import PlanningError


def check_seed(seed: Any, who: str) -> int:
    """A seed must be a non-negative integer (numpy's generators take no other)."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise PlanningError(f"{who}: seed must be a non-negative integer, got {seed!r}")
    if seed < 0:
        raise PlanningError(f"{who}: seed must be a non-negative integer, got {seed}")
    return int(seed)


def make_rng(seed: Any, who: str) -> np.random.Generator:
    """``numpy.random.default_rng(seed)`` after :func:`check_seed`."""
    return np.random.default_rng(check_seed(seed, who))
