"""Benchmark campaigns: our planners, OMPL's and HPP's on the same problems (``bench`` extra).

==================  ===============================================================
module              what
==================  ===============================================================
:mod:`.spec`        problem configurations, planner ids, runs, campaign configuration
:mod:`.registry`    known names, sweeps, which peers are installed
:mod:`.worker`      one run of ours or OMPL's, in a fresh process
:mod:`.peers`       the OMPL adapter, the HPP job writer and the HPP worker script
:mod:`.execute`     one run in its own process, outside time limit, re-check
:mod:`.recheck`     dense, margin-free re-check of returned paths
:mod:`.executors`   local threads or Dask (LocalCluster or an existing cluster)
:mod:`.results`     one file per finished run; the tidy table (CSV, Parquet)
:mod:`.campaign`    the resumable campaign runner
:mod:`.analysis`    success rates, medians, ratios, narrowest clearances
:mod:`.export`      OMPL benchmark logs and the Planner Arena database
:mod:`.plots`       matplotlib figures
:mod:`.machine`     the machine and package versions
:mod:`.report`      ``README.md`` of a campaign
==================  ===============================================================

The command ``hpp-irrt bench`` is :mod:`hpp_irrt.cli.bench`; the rows of the table are
:class:`hpp_irrt.records.RunResult`.

The core package never imports this subpackage; the peers (``ompl``, HPP) are imported
only by the processes that run them.
"""

from .campaign import Campaign, CampaignOptions, CampaignSummary
from .execute import ExecutionOptions, execute_run
from .spec import BenchError, CampaignConfig, PlannerId, ProblemConfig, RunSpec

__all__ = [
    "BenchError",
    "Campaign",
    "CampaignConfig",
    "CampaignOptions",
    "CampaignSummary",
    "ExecutionOptions",
    "PlannerId",
    "ProblemConfig",
    "RunSpec",
    "execute_run",
]
