"""The results of a campaign: one :class:`~hpp_irrt.records.RunResult` row per run (the row
of :mod:`hpp_irrt.records`, whose figures are a run record's), stored one file per run.

A campaign folder ``DIR`` holds::

    DIR/campaign.json        the configuration (a DIR belongs to one campaign)
    DIR/runs/<key>.json      one finished run (figures, verdicts, paths)
    DIR/logs/<key>.log       the worker's standard error (diagnostics, tracebacks)
    DIR/results.csv          the tidy table, one row per run (no paths)
    DIR/results.parquet      the same table

A run is finished when its file exists: a campaign that is started again skips it
(resumability), whatever killed the previous one.
"""

from __future__ import annotations

import json
import logging
import os
from dataclasses import asdict, fields
from pathlib import Path

from ..records import RunResult

log = logging.getLogger(__name__)

#: Status of a run. ``solved``: a path; ``unsolved``: the planner gave up (time or
#: iteration limit); ``failed``: the run raised or the worker crashed; ``killed``: the
#: worker outlived the outside time limit and was killed; ``skipped``: not run.
STATUSES = ("solved", "unsolved", "failed", "killed")


#: Columns of the table, in order.
COLUMNS = [f.name for f in fields(RunResult) if f.name not in ("path", "path_before_shortcut")]


class RunStore:
    """The ``runs/`` folder of a campaign: finished runs, one JSON file each."""

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)
        self.runs = self.folder / "runs"
        self.logs = self.folder / "logs"

    def file(self, key: str) -> Path:
        return self.runs / f"{key}.json"

    def done(self) -> set[str]:
        if not self.runs.is_dir():
            return set()
        return {p.stem for p in self.runs.glob("*.json")}

    def save(self, result: RunResult) -> None:
        self.runs.mkdir(parents=True, exist_ok=True)
        file = self.file(result.key)
        tmp = file.with_suffix(".tmp")
        tmp.write_text(json.dumps(asdict(result)))
        os.replace(tmp, file)  # atomic: a run is either finished or not there

    def load(self, keys: set[str] | None = None) -> list[RunResult]:
        results = []
        for file in sorted(self.runs.glob("*.json")) if self.runs.is_dir() else []:
            if keys is not None and file.stem not in keys:
                continue
            try:
                results.append(RunResult.from_dict(json.loads(file.read_text())))
            except (json.JSONDecodeError, TypeError) as exc:
                log.warning("ignoring unreadable run file %s: %s", file, exc)
        return results


def table(results: list[RunResult]):
    """The tidy table (``pandas.DataFrame``), one row per run, columns :data:`COLUMNS`."""
    import pandas as pd

    frame = pd.DataFrame([r.to_row() for r in results], columns=COLUMNS)
    return frame.sort_values(["config", "label", "seed"], kind="stable").reset_index(drop=True)


def write_table(results: list[RunResult], folder: str | Path) -> tuple[Path, Path | None]:
    """``results.csv`` and (if pyarrow is there) ``results.parquet`` in ``folder``."""
    folder = Path(folder)
    frame = table(results)
    csv = folder / "results.csv"
    frame.to_csv(csv, index=False)
    parquet: Path | None = folder / "results.parquet"
    try:
        frame.to_parquet(parquet, index=False)
    except ImportError as exc:
        log.warning("no Parquet file (%s): pip install pyarrow", exc)
        parquet = None
    return csv, parquet
