"""The path-validation interface (HPP's ``PathValidation``): the longest valid prefix of each
of many local paths, and what a record needs to say which validation ran.

What a caller needs decides what a validation computes (:data:`Prefix`): the *longest* valid
prefix (an extension that adds the point where an obstacle stopped it), a valid prefix up to
the first contact *found* (a greedy connection that adds nodes every ε along it), or *none*
(only whether each path is valid: goal links, shortcuts, OMPL-style extensions): a path
found invalid costs no more checks, and the end of each is checked first, as OMPL's motion
validators do — most invalid extensions stop there after one check.

Two kinds: :class:`~hpp_irrt.validation.ContinuousPathValidation` (certified without a
margin, the default of a :class:`~hpp_irrt.problem.Problem`) and
:class:`~hpp_irrt.validation.DiscretizedPathValidation` (samples every ``resolution``,
certified only by the checker's security margin).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any, ClassVar, Literal

import numpy as np

from ..steering.local_path import LocalPaths
from .collision import CollisionChecker

#: What :meth:`PathValidation.validate` computes of an invalid path: its longest valid
#: prefix (within ``resolution``), a valid prefix up to the first contact found, or nothing
#: (``t`` is then only a valid prefix, possibly 0).
Prefix = Literal["longest", "found", "none"]
PREFIXES = ("longest", "found", "none")


@dataclass
class EdgeResults:
    """Validation of K local paths: the longest valid prefix of each.

    Attributes:
        t: (K,) parameter where the valid prefix ends; ``t == length`` for a valid path.
        q: (K, nq) configuration there.
        length: (K,) length of each whole local path.
    """

    t: np.ndarray
    q: np.ndarray
    length: np.ndarray

    @property
    def valid(self) -> np.ndarray:
        return self.t >= self.length


class PathValidation(ABC):
    """Validates local paths with a :class:`CollisionChecker` at a ``resolution``.

    Args:
        checker: the validity checker (its security margin is kept by every check).
        resolution: natural-metric metres: the sample spacing on straight paths (and the
            precision of the longest valid prefix).
    """

    kind: ClassVar[str] = "validation"

    def __init__(self, checker: CollisionChecker, resolution: float) -> None:
        if not resolution > 0:
            raise ValueError(f"resolution must be > 0, got {resolution}")
        self.checker = checker
        self.space = checker.space
        self.resolution = float(resolution)

    @property
    @abstractmethod
    def certified(self) -> bool:
        """Whether accepted edges are collision free between their checked samples too."""

    def describe(self) -> dict[str, Any]:
        """Which validation runs, with what settings (records and benchmark rows)."""
        return {
            "kind": self.kind,
            "resolution": self.resolution,
            "security_margin": self.checker.security_margin,
            "certified": self.certified,
        }

    @abstractmethod
    def validate(self, paths: LocalPaths, prefix: Prefix = "longest") -> EdgeResults:
        """Valid prefix of each local path (the start of each is assumed valid): the longest,
        or what ``prefix`` asks for (:data:`Prefix`); ``valid`` is exact in every case."""
