"""A benchmark campaign: every run of a :class:`CampaignConfig`, resumable, then the report.

:meth:`Campaign.run`:

1. checks the names (unknown ones fail, listing the known ones) and which peers are
   installed (the planners of a missing peer are skipped, saying what to install);
2. refuses an output folder that holds another campaign's results (``campaign.json``
   differs), and skips the runs already in it (resumability);
3. executes the pending runs on the executor (local threads or Dask), each in its own
   process with its own seed and an outside time limit, saving each result as it comes,
   with a progress bar;
4. writes the tidy table (CSV, Parquet) and, if asked, the exports, plots and report
   (:mod:`.export`, :mod:`.plots`, :mod:`.report` — imported only then).
"""

from __future__ import annotations

import json
import logging
import os
import sys
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

from .execute import ExecutionOptions, execute_run
from .executors import make_executor
from .registry import Availability, check_config
from .results import RunResult, RunStore, write_table
from .spec import BenchError, CampaignConfig, RunSpec

log = logging.getLogger(__name__)

CONFIG_FILE = "campaign.json"


@dataclass
class CampaignOptions:
    """How to run a campaign (none of these change its results).

    Attributes:
        out: the campaign folder (see :mod:`.results`).
        executor: ``dask`` (a LocalCluster, default) or ``local`` (threads).
        scheduler: address of an existing Dask scheduler (``tcp://HOST:8786``).
        workers: concurrent runs (default: the machine's cores).
        dask_processes: LocalCluster workers are processes (default) or threads; runs are
            subprocesses either way.
        execution: how each run is executed (HPP interpreter, outside-limit grace).
        report: where to write the report (``None``: ``out/README.md``; ``False``-like
            empty string: no report).
        progress: show a progress bar on standard error.
        command: the command line, quoted in the report.
        table_every: rewrite the table after this many new results.
    """

    out: Path
    executor: str = "dask"
    scheduler: str | None = None
    workers: int | None = None
    dask_processes: bool = True
    execution: ExecutionOptions = field(default_factory=ExecutionOptions)
    report: Path | str | None = None
    progress: bool = True
    command: str = ""
    table_every: int = 10


@dataclass
class CampaignSummary:
    """What :meth:`Campaign.run` did."""

    total: int
    already_done: int
    executed: int
    skipped: dict[str, str]
    seconds: float
    table: Path | None = None
    report: Path | None = None


class Campaign:
    """Runs a campaign configuration into a folder (see the module docstring)."""

    def __init__(self, config: CampaignConfig, options: CampaignOptions) -> None:
        self.config = config
        self.options = options
        self.out = Path(options.out)
        self.store = RunStore(self.out)

    # -- folder ----------------------------------------------------------------------------
    def check_folder(self) -> None:
        """Create the folder or check that it belongs to this campaign."""
        if self.out.exists() and not self.out.is_dir():
            raise BenchError(f"{self.out} is a file, not a campaign folder: choose another out")
        file = self.out / CONFIG_FILE
        if file.exists():
            try:
                theirs = CampaignConfig.from_dict(json.loads(file.read_text()))
            except (json.JSONDecodeError, KeyError, TypeError, ValueError) as exc:
                raise BenchError(f"{file}: unreadable campaign configuration ({exc})") from None
            diff = self.config.differences(theirs)
            if diff:
                raise BenchError(
                    f"{self.out} holds the results of another campaign configuration "
                    f"({'; '.join(diff)}); choose another --out folder, or remove {file} and "
                    "runs/ to start over"
                )
            return
        if self.store.runs.is_dir() and any(self.store.runs.iterdir()):
            raise BenchError(f"{self.out} holds runs but no {CONFIG_FILE}: not a campaign folder")
        self.out.mkdir(parents=True, exist_ok=True)
        file.write_text(json.dumps(self.config.to_dict(), indent=1))

    def plan(self, availability: Availability) -> tuple[list[RunSpec], int]:
        """The runs still to do (runnable peers only) and how many are already done."""
        done = self.store.done()
        runs = [r for r in self.config.runs() if availability.runnable(r.planner)]
        pending = [r for r in runs if r.key not in done]
        return pending, len(runs) - len(pending)

    # -- running ---------------------------------------------------------------------------
    def run(self, finalize: bool = True) -> CampaignSummary:
        start = time.perf_counter()
        availability = check_config(self.config, self.options.execution.hpp_python)
        self.check_folder()
        availability = self._with_recorded_peers(availability)
        pending, done = self.plan(availability)
        total = len(pending) + done
        log.info("%d runs: %d done already, %d to run", total, done, len(pending))
        executed = 0
        if pending:  # a session that runs nothing (a report rewrite) is not recorded
            commit = self._write_machine()
            executed = self._execute(pending, done, total, commit)
        results = self.results()
        csv, _ = write_table(results, self.out) if results else (None, None)
        summary = CampaignSummary(
            total, done, executed, availability.skipped, time.perf_counter() - start, csv
        )
        self._write_meta(availability)
        if finalize and results:
            summary.report = self.finalize(results, availability)
        return summary

    def _execute(self, pending: list[RunSpec], done: int, total: int, commit: str) -> int:
        executor = make_executor(
            self.options.executor, self.options.scheduler, self.options.workers
        )
        log.info("executing on %s", executor.describe())
        self.store.logs.mkdir(parents=True, exist_ok=True)
        options = asdict(self.options.execution)
        bar = self._progress(len(pending), done, total)
        executed = 0
        try:
            items = [r.to_dict() for r in pending]
            for data in executor.map_unordered(execute_run, items, options):
                stderr = data.pop("stderr", "")
                result = RunResult.from_dict(data)
                result.commit = commit  # the session's, not HEAD's when the run ended
                if stderr.strip():
                    (self.store.logs / f"{result.key}.log").write_text(stderr)
                self.store.save(result)
                executed += 1
                if bar is not None:
                    bar.set_postfix_str(
                        f"{result.label} {result.config} s{result.seed}: {result.status}"
                    )
                    bar.update(1)
                if executed % self.options.table_every == 0:
                    write_table(self.results(), self.out)
        finally:
            if bar is not None:
                bar.close()
            executor.close()
        return executed

    def _progress(self, n: int, done: int, total: int):
        if not self.options.progress:
            return None
        try:
            from tqdm import tqdm
        except ImportError:
            log.warning("no progress bar: pip install tqdm")
            return None
        return tqdm(total=n, desc=f"runs ({done}/{total} done before)", file=sys.stderr)

    def results(self) -> list[RunResult]:
        """Finished runs of this campaign's configuration."""
        keys = {r.key for r in self.config.runs()}
        return self.store.load(keys)

    def _write_machine(self) -> str:
        """``machine.json``: where and with what the runs executed (kept from the first
        session of the campaign; later sessions add theirs). Returns the session's commit."""
        from .machine import machine_info

        file = self.out / "machine.json"
        sessions = json.loads(file.read_text()) if file.exists() else []
        info = machine_info()
        info["command"] = self.options.command
        info["started"] = time.strftime("%Y-%m-%d %H:%M:%S")
        info["executor"] = self.options.scheduler or self.options.executor
        info["workers"] = self.options.workers or os.cpu_count()
        sessions.append(info)
        file.write_text(json.dumps(sessions, indent=1))
        return str(info["commit"])

    def _with_recorded_peers(self, availability: Availability) -> Availability:
        """``availability`` with the peers that cannot run now but whose every run of the
        campaign is finished (a report rewritten without ``--hpp-python``): not skipped, and
        their versions as ``peers.json`` recorded them when they ran."""
        runs = self.config.runs()
        back = {
            p
            for p in availability.skipped
            if all(self.store.file(r.key).exists() for r in runs if str(r.planner) == p)
        }
        if not back:
            return availability
        file = self.out / "peers.json"
        recorded = json.loads(file.read_text()).get("versions", {}) if file.exists() else {}
        versions = dict(availability.versions)
        for library in {p.split(":")[0] for p in back}:
            if library not in versions and library in recorded:
                versions[library] = recorded[library]
        skipped = {p: why for p, why in availability.skipped.items() if p not in back}
        return replace(availability, skipped=skipped, versions=versions)

    def _write_meta(self, availability: Availability) -> None:
        meta = {"skipped": availability.skipped, "versions": availability.versions}
        (self.out / "peers.json").write_text(json.dumps(meta, indent=1))

    # -- outputs ---------------------------------------------------------------------------
    def finalize(self, results: list[RunResult], availability: Availability) -> Path | None:
        """OMPL logs and Planner Arena database, plots, and the report."""
        from . import export, plots, report

        export.write_ompl_logs(results, self.config, self.out)
        figures = plots.make_plots(results, self.out / "plots")
        if self.options.report == "":
            return None
        target = Path(self.options.report) if self.options.report else self.out / "README.md"
        return report.write_report(
            target,
            results,
            self.config,
            self.out,
            figures,
            availability,
            self.options.command,
            self.options.execution.hpp_python,
        )
