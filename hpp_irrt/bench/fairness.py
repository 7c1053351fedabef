"""What each planner of a campaign effectively checked: its edge validation and its margin.

A benchmark compares like with like only if every planner checks the same thing. The row of
each run records the validation that ran (:class:`EffectiveValidation`), derived from the
problem and the planner's library, so that the report prints it per problem from the rows
instead of assuming the shipped problems' settings:

- ours: the problem's path validation (``continuous``: certified without a margin, or
  ``discretized``: samples every ``resolution``, certified only with the certified margin);
- OMPL: its discrete motion validator every ``resolution``, with the problem's security
  margin on every collision request of its validity checker;
- HPP: ``DiscretizedCollision`` every ``resolution``; pyhpp exposes no margin, so it is applied
  by inflating the robot's collision primitives — meshes cannot be inflated, so a robot with a
  mesh runs with no margin at all.

When our validation is continuous (margin 0, certified) the peers run margin-free at the same
resolution: the same free space, but their edges are checked at samples only — *not*
certified (a path can graze an obstacle between two samples; the re-check says when).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from ..problem import Problem
from ..validation.discretized import certified_margin


@dataclass(frozen=True)
class EffectiveValidation:
    """The edge validation a planner ran and the security margin its checks kept.

    Attributes:
        validation: ``continuous`` or ``discretized`` (samples every ``resolution``).
        resolution: the validation's resolution (natural-metric metres of the problem).
        security_margin: the smallest margin (m) any of its collision checks kept.
        certified: whether its accepted edges are collision free between samples too.
    """

    validation: str
    resolution: float
    security_margin: float
    certified: bool

    def columns(self) -> dict[str, object]:
        """The row columns of a :class:`~hpp_irrt.records.RunResult`."""
        return {
            "validation": self.validation,
            "resolution": self.resolution,
            "security_margin": self.security_margin,
            "certified": self.certified,
        }


def _sampled(problem: Problem, margin: float) -> EffectiveValidation:
    """Discrete samples every ``resolution`` with ``margin``: certified only by a margin of at
    least the certified margin ½·resolution·κ."""
    needed = certified_margin(problem.resolution, problem.space.point_speed)
    return EffectiveValidation(
        "discretized", problem.resolution, margin, bool(margin >= needed * (1 - 1e-12))
    )


def robot_meshes(urdf: str | Path) -> list[str]:
    """Collision geometries of a robot URDF that are meshes (HPP cannot inflate them)."""
    root = ET.parse(urdf).getroot()
    return [
        f"{link.get('name')}: {mesh.get('filename', '?')}"
        for link in root.iter("link")
        for collision in link.iter("collision")
        for mesh in collision.iter("mesh")
    ]


def ours(problem: Problem) -> EffectiveValidation:
    """Our planners: the problem's own path validation and checker margin."""
    v = problem.path_validation
    return EffectiveValidation(
        v.kind, v.resolution, problem.checker.security_margin, bool(v.certified)
    )


def ompl(problem: Problem) -> EffectiveValidation:
    """OMPL: samples every ``resolution``, the problem's margin on every request."""
    return _sampled(problem, problem.security_margin)


def hpp(problem: Problem) -> EffectiveValidation:
    """HPP: samples every ``resolution``; the margin by inflation of the robot's primitives,
    none where the robot has a collision mesh."""
    margin = problem.security_margin
    if margin > 0 and robot_meshes(problem.robot.urdf):
        margin = 0.0
    return _sampled(problem, margin)


def effective(library: str, problem: Problem) -> EffectiveValidation:
    """The validation that a planner of ``library`` (ours, ompl, hpp) runs on ``problem``."""
    by_library = {"ours": ours, "ompl": ompl, "hpp": hpp}
    if library not in by_library:
        raise ValueError(f"unknown planner library {library!r}; known: {', '.join(by_library)}")
    return by_library[library](problem)
