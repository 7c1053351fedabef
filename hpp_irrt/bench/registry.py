"""Names a campaign accepts — problems, sweeps, planners, users — and which peers can run.

Unknown names fail early with the list of the known ones. A peer library that is not
installed does not fail the campaign: its planners are *skipped* (reported, with what to
install) and the rest runs.
"""

from __future__ import annotations

import logging
import sys
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import ProblemError
from ..problem import find_problem_file, shipped_problems
from .peers import hpp_peer, hpp_worker, ompl_peer
from .spec import OUR_PLANNERS, PEERS, USERS, BenchError, CampaignConfig, PlannerId, ProblemConfig

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

log = logging.getLogger(__name__)


def generator_parameters(name: str) -> tuple[str | None, dict]:
    """The scene generator of problem ``name`` and its default parameters."""
    try:
        source = find_problem_file(name)
    except ProblemError as exc:
        raise BenchError(str(exc)) from None
    data = tomllib.loads(Path(source).read_text())
    scene = data.get("scene", {})
    return scene.get("generator"), dict(scene.get("parameters", {}))


def expand_problems(problems: list[ProblemConfig], sweeps: dict[str, list]) -> list[ProblemConfig]:
    """Each problem, times every value of each sweep parameter its generator takes.

    Raises :class:`BenchError` for an unknown problem, a parameter given to a problem that
    has no scene generator, or a sweep that applies to no problem.
    """
    out: list[ProblemConfig] = []
    used = set()
    for problem in problems:
        generator, defaults = generator_parameters(problem.name)
        if problem.parameters and generator is None:
            raise BenchError(
                f"problem {problem.name!r} has no scene generator: it takes no parameters "
                f"({problem.id})"
            )
        configs = [problem]
        for key, values in sweeps.items():
            if generator is None or key not in defaults:
                continue
            used.add(key)
            configs = [c.with_parameter(key, v) for c in configs for v in values]
        out += [c for c in configs if c not in out]
    unused = set(sweeps) - used
    if unused:
        raise BenchError(
            f"sweep parameter(s) {sorted(unused)} apply to none of the problems "
            f"{[p.name for p in problems]}"
        )
    return out


@dataclass
class Availability:
    """Which planners can run; the others with the reason and what to install."""

    skipped: dict[str, str] = field(default_factory=dict)
    versions: dict[str, dict] = field(default_factory=dict)

    def runnable(self, planner: PlannerId) -> bool:
        return str(planner) not in self.skipped


def check_config(config: CampaignConfig, hpp_python: str | None = None) -> Availability:
    """Validate every name of ``config``; find which peers are installed."""
    for problem in config.problems:
        generator_parameters(problem.name)  # raises listing the shipped problems
    bad_users = [u for u in config.users if u not in USERS]
    if bad_users:
        raise BenchError(f"unknown user level(s) {bad_users}; known: {', '.join(USERS)}")
    availability = Availability()
    ompl_ok, ompl_reason = ompl_peer.available()
    hpp_ok, hpp_reason = None, ""
    for planner in config.planners:
        if planner.library == "ours":
            if planner.name not in OUR_PLANNERS:
                raise BenchError(
                    f"unknown planner {planner.name!r}; known: {', '.join(OUR_PLANNERS)}, "
                    + ", ".join(f"{p}:NAME" for p in PEERS)
                )
        elif planner.library == "ompl":
            if not ompl_ok:
                availability.skipped[str(planner)] = f"{ompl_reason}: {PEERS['ompl']}"
                continue
            names = ompl_peer.planner_names()
            if planner.name not in names:
                raise BenchError(
                    f"unknown OMPL planner {planner.name!r}; known: {', '.join(names)}"
                )
            availability.versions["ompl"] = {"ompl": ompl_peer.version()}
        elif planner.library == "hpp":
            if hpp_ok is None:
                python = hpp_peer.interpreter(hpp_python)
                hpp_ok, hpp_reason = hpp_peer.available(python)
                if hpp_ok:
                    availability.versions["hpp"] = hpp_peer.probe(python)
            if not hpp_ok:
                availability.skipped[str(planner)] = f"{hpp_reason}; install HPP in {PEERS['hpp']}"
                continue
            names = availability.versions["hpp"].get("planners") or list(hpp_worker.PLANNERS)
            if planner.name not in names:
                raise BenchError(f"unknown HPP planner {planner.name!r}; known: {', '.join(names)}")
    for name, reason in availability.skipped.items():
        log.warning("skipping %s: %s", name, reason)
    return availability


def known_problems() -> list[str]:
    return shipped_problems()
