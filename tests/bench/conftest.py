"""Fixtures of the benchmark tests: tiny campaigns on ``easy`` with an iteration limit, so
that our planners' results do not depend on timing."""

from __future__ import annotations

from pathlib import Path

import pytest

from hpp_irrt.bench import CampaignConfig, CampaignOptions, PlannerId, ProblemConfig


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
