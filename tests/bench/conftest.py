"""Fixtures of the benchmark tests: tiny campaigns on ``easy`` with an iteration limit, so
that our planners' results do not depend on timing."""

from __future__ import annotations

from pathlib import Path

import pytest

from hpp_irrt.bench import CampaignConfig, CampaignOptions, PlannerId, ProblemConfig
from hpp_irrt.bench.recheck import COLLISION_FREE, FINER
from hpp_irrt.bench.results import RunResult
from hpp_irrt.problem import load_problem


def small_config(planners=("rrt",), seeds=(0, 1), **kwargs) -> CampaignConfig:
    return CampaignConfig(
        problems=[ProblemConfig("easy")],
        planners=[PlannerId.parse(p) for p in planners],
        users=["medium"],
        seeds=list(seeds),
        time_limit=20.0,
        iteration_limit=4000,
        **kwargs,
    )


def local_options(out: Path, **kwargs) -> CampaignOptions:
    kwargs.setdefault("report", "")
    return CampaignOptions(out=out, executor="local", workers=2, progress=False, **kwargs)


@pytest.fixture
def no_peers(monkeypatch):
    """Pretend neither OMPL nor HPP is installed."""
    from hpp_irrt.bench.peers import hpp_peer, ompl_peer

    monkeypatch.setattr(ompl_peer, "available", lambda: (False, "ompl is not importable (test)"))
    monkeypatch.setattr(
        hpp_peer, "available", lambda python: (False, "no HPP interpreter given (test)")
    )


def make_result(
    config: str, label: str, seed: int, solved: bool, time: float = 1.5, parameters: str = "{}"
) -> RunResult:
    """A hand-made row (no run) for tests of the exports and the analysis."""
    guided = label.split(":")[0] in ("irrt", "birrt")
    planner, _, user = label.partition(":") if guided else (label, "", "")
    library = planner.split(":")[0] if ":" in planner else "ours"
    return RunResult(
        key=f"{config}-{label}-{seed}",
        problem=config.split(":")[0],
        config=config,
        parameters=parameters,
        planner=planner,
        library=library,
        user=user,
        label=label,
        seed=seed,
        time_limit=5.0,
        iteration_limit=None,
        status="solved" if solved else "unsolved",
        solved=solved,
        time=time if solved else 5.0,
        iterations=100,
        nodes=50,
        collision_checks=None if library == "hpp" else 1000,
        collision_seconds=None,
        checks_per_second=None,
        path_length_before_shortcut=3.0 if solved else None,
        path_length=2.5 if solved else None,
        shortcut_time=0.1,
        failure="" if solved else "time limit 5 s",
        recheck="collision free" if solved else "-",
        recheck_samples=10,
        recheck_depth=0.0,
        wall_time=2.0,
        host="test",
    )


def assert_solved_on_the_problem(row: dict, name: str = "easy") -> None:
    """A peer's row is a path of problem ``name``: from its start to its goal, re-checked
    collision free by hpp-irrt's checker, sample by sample along its whole length."""
    import numpy as np

    problem = load_problem(name)
    assert row["status"] == "solved", row["failure"]
    path = np.asarray(row["path"], dtype=float)
    assert path.shape[1] == problem.space.nq
    assert problem.space.distance(path[0], problem.q_start) < 1e-6
    assert problem.space.distance(path[-1], problem.q_goal) < 1e-6
    assert row["recheck"] == COLLISION_FREE and row["recheck_depth"] == 0.0
    step = problem.resolution / FINER
    assert row["recheck_samples"] >= row["path_length"] / step  # the whole path was sampled
