"""The campaign report: a Markdown file written by the runner, never by hand.

It holds the command, the machine (from ``DIR/machine.json``, recorded when the runs
executed), the setup that makes the problems the same for every planner, the key ratios
(checks per second of our RRT ÷ OMPL's RRT, the narrowest clearance each planner solves in
≥ 90 % of its runs, IRRT's time-to-solution ratios against every peer), success rates,
censored median times, the re-check verdicts of the returned paths, IRRT's device-loop
rates, the plots and the exports.
"""

from __future__ import annotations

import json
import os
import shlex
from datetime import datetime
from pathlib import Path

import numpy as np

from . import analysis
from .machine import machine_info
from .recheck import COLLIDES
from .registry import Availability
from .results import RunResult
from .spec import CampaignConfig


def _md_table(header: list[str], rows: list[list[str]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return lines + [""]


def _seconds(cell: analysis.Cell | None) -> str:
    if cell is None:
        return "-"
    text = f"{cell.median_time:.3g}"
    return f"≥ {text}" if cell.censored else text


def _rate(cell: analysis.Cell | None) -> str:
    if cell is None:
        return "-"
    return f"{100 * cell.success:.0f} % ({cell.solved}/{cell.runs})"


def _kchecks(value: float | None) -> str:
    return "-" if value is None else f"{value / 1000:.1f} k/s"


def _load_machine(folder: Path) -> list[dict]:
    file = folder / "machine.json"
    if file.exists():
        try:
            return json.loads(file.read_text())
        except json.JSONDecodeError:
            pass
    return [machine_info()]


def _resume_command(recorded: str, folder: Path) -> str:
    """The campaign's command with ``--out`` the folder this report is about: what resumes
    it (the recorded ``--out`` may be a scratch folder the results were copied from)."""
    if not recorded:
        return "hpp-irrt bench ..."
    try:
        words = shlex.split(recorded)
    except ValueError:  # an unbalanced quote: quote it as recorded
        return recorded
    for k, word in enumerate(words):
        if word == "--out" and k + 1 < len(words):
            words[k + 1] = str(folder)
        elif word.startswith("--out="):
            words[k] = f"--out={folder}"
    return shlex.join(words)


def _rel(target: Path, start: Path) -> str:
    return os.path.relpath(Path(target).resolve(), Path(start).resolve())


def write_report(
    file: str | Path,
    results: list[RunResult],
    config: CampaignConfig,
    folder: str | Path,
    figures: dict[str, Path],
    availability: Availability,
    command: str = "",
    hpp_python: str | None = None,
) -> Path:
    """Write the report of ``results`` to ``file``; returns its path."""
    file, folder = Path(file), Path(folder)
    file.parent.mkdir(parents=True, exist_ok=True)
    text = render(results, config, folder, figures, availability, command, file.parent)
    file.write_text(text)
    return file


def render(
    results: list[RunResult],
    config: CampaignConfig,
    folder: Path,
    figures: dict[str, Path],
    availability: Availability,
    command: str,
    base: Path,
) -> str:
    table = analysis.cells(results)
    labels = analysis.labels_in_order(results)
    configs = analysis.configs_in_order(results)
    sessions = _load_machine(folder)
    machine = sessions[0]
    irrt = [lb for lb in labels if lb.startswith(("irrt:", "birrt:"))]
    peers = [lb for lb in labels if not lb.startswith(("irrt:", "birrt:"))]
    expected = len(config.runs()) - sum(
        1 for r in config.runs() if not availability.runnable(r.planner)
    )
    out: list[str] = [
        "# Benchmark campaign: hpp-irrt against OMPL and HPP",
        "",
        f"*Written by `hpp-irrt bench` on {datetime.now():%Y-%m-%d %H:%M} from the results in "
        f"[`{_rel(folder, base)}`]({_rel(folder, base)}) — do not edit: rerun the command "
        "(finished runs are skipped, the report is rewritten).*",
        "",
        f"{len(results)} runs of {expected} planned"
        + (" (campaign incomplete)" if len(results) < expected else "")
        + f"; {len(configs)} problem configurations, {len(labels)} planners, "
        f"{len(config.seeds)} seeds each.",
        "",
        "## Command",
        "",
        "```sh",
        _resume_command(machine.get("command") or command, folder).replace(" --", " \\\n  --"),
        "```",
        "",
    ]
    out += _machine_section(sessions, availability, results)
    concurrency = _concurrency(sessions)
    out += _setup_section(results, config, configs, labels, concurrency)
    out += _key_ratios(results, table, configs, labels, irrt, peers)
    out += ["## Success rates", "", "Share of runs that returned a path within the limit.", ""]
    out += _md_table(
        ["configuration", *labels],
        [[c, *(_rate(table.get((c, lb))) for lb in labels)] for c in configs],
    )
    out += [
        "## Median time to solution (s)",
        "",
        "The planner's own time; unsolved runs count at the time limit, so `≥` marks a "
        "median at the limit (half the runs or more unsolved).",
        "",
    ]
    out += _md_table(
        ["configuration", "limit (s)", *labels],
        [
            [c, f"{config.limit_for(_config_of(results, c)):g}"]
            + [_seconds(table.get((c, lb))) for lb in labels]
            for c in configs
        ],
    )
    out += _recheck_section(results, table, configs, labels)
    out += _lengths_section(table, configs, labels)
    out += _device_section(results, irrt, concurrency)
    out += _figures_section(figures, base)
    out += _exports_section(folder, base, availability)
    out += _cluster_section()
    return "\n".join(out)


def _config_of(results: list[RunResult], config_id: str):
    from .spec import ProblemConfig

    return ProblemConfig.parse(config_id)


def _machine_section(
    sessions: list[dict], availability: Availability, results: list[RunResult]
) -> list[str]:
    m = sessions[0]
    packages = ", ".join(f"{k} {v}" for k, v in (m.get("packages") or {}).items())
    hpp = availability.versions.get("hpp", {}).get("versions", {})
    hpp_text = ", ".join(f"{k} {v}" for k, v in hpp.items()) if hpp else "not used"
    rows = [
        ["host", m.get("host", "?")],
        ["`nproc`", str(m.get("nproc", "?"))],
        ["CPU", m.get("cpu", "?")],
        ["memory", f"{m['memory_gb']:.1f} GB" if m.get("memory_gb") else "?"],
        ["OS", m.get("os", "?")],
        ["Python", m.get("python", "?")],
        ["packages", packages],
        ["HPP venv", hpp_text],
        ["executor", f"{m.get('executor', '?')}, {_concurrency(sessions)}"],
        [
            "sessions (hpp-irrt commit)",
            ", ".join(f"{s.get('started', '?')} (`{s.get('commit', '?')}`)" for s in sessions),
        ],
        ["runs per hpp-irrt commit", _runs_per_commit(results)],
    ]
    return ["## Machine", "", *_md_table(["", ""], rows)]


def _runs_per_commit(results: list[RunResult]) -> str:
    """Which code ran which runs, e.g. ``abc1234: 600 (ours); not recorded: 480 (hpp, ompl)``."""
    by_commit: dict[str, list[RunResult]] = {}
    for r in results:
        by_commit.setdefault(r.commit, []).append(r)
    parts = []
    for commit in sorted(by_commit, key=lambda c: (c == "", c)):
        runs = by_commit[commit]
        libraries = ", ".join(sorted({r.library for r in runs}))
        name = f"`{commit}`" if commit else "not recorded (runs older than per-run commits)"
        parts.append(f"{name}: {len(runs)} ({libraries})")
    return "; ".join(parts)


def _concurrency(sessions: list[dict]) -> str:
    """How many runs shared the machine, in words, from the sessions' executors."""
    workers = sorted({s.get("workers") for s in sessions if s.get("workers")})
    if not workers:
        return "an unrecorded number of concurrent runs"
    if workers == [1]:
        return "one run at a time"
    return " or ".join(str(w) for w in workers) + " concurrent runs"


def _setup_section(results, config, configs, labels, concurrency: str) -> list[str]:
    limits = ", ".join(f"`{c}` {config.limit_for(_config_of(results, c)):g} s" for c in configs)
    return [
        "## Setup: the same problem for every planner",
        "",
        f"- Configurations and time limits: {limits}. Seeds "
        f"{min(config.seeds)}–{max(config.seeds)} for every planner"
        + (f"; iteration limit {config.iteration_limit}" if config.iteration_limit else "")
        + ".",
        "- Same models: the robot and obstacle URDFs of the problem file, loaded by "
        "Pinocchio for hpp-irrt and OMPL (OMPL's validity checker calls "
        "`pinocchio.computeCollisions` on our very models) and by HPP's own URDF loader; "
        "same bounds, start, goal.",
        "- Same resolution and margin, per problem (the table below, read from the rows): "
        "OMPL's motion validator checks every `resolution` (translation step `resolution` "
        "metres, rotation step `resolution / w` radians, `w` the rotation weight) with the "
        "problem's security margin on every `CollisionRequest` of its validity checker; "
        "HPP's `DiscretizedCollision` checks every `resolution`, and since pyhpp exposes no "
        "margin HPP's robot collision *primitives* are inflated by it — a mesh cannot be "
        "inflated, so a robot with a collision mesh runs HPP with no margin. Where our "
        "validation is continuous (certified, margin 0) the peers run margin-free at the "
        "same resolution: the same free space, but their edges are checked at samples only "
        "and are **not certified**.",
        "- Same metric and step: OMPL's compound distance weighs rotation as ours "
        "(`‖Δp‖ + w·θ`, the L1 form of our `√(‖Δp‖² + w²θ²)`), its range is our "
        "`extend_step`; HPP keeps its defaults (steering method, extension).",
        "- Each run is its own process with its own seed (OMPL and HPP get `seed + 1`: "
        "both treat 0 as 1), one thread of collision checking; "
        f"{concurrency} (the executor row above). IRRT runs add the simulated user's "
        "device-loop process (1 kHz), as in interactive use. Times are the planner's own "
        "(not process start or loading). Timings come from a shared VM: other processes' "
        "load is recorded per run (`load_at_start` in the table's `extra`).",
        "- Every returned path is **re-checked** by hpp-irrt's checker with *no* margin "
        "every `resolution / 10` (HPP's paths at samples of its own `Path.eval`).",
        _load_line(results),
        "",
        *_validation_section(results, configs, labels),
    ]


def _checked(rows: list[RunResult]) -> str:
    """The validations of ``rows`` (one planner on one problem), e.g. ``continuous,
    margin 0, certified``; several if the rows differ, "not recorded" for old rows."""
    seen = []
    for r in rows:
        if not r.validation:
            text = "not recorded"
        else:
            margin = r.security_margin or 0.0
            text = f"{r.validation}, margin {margin:.3g}, " + (
                "certified" if r.certified else "**not certified**"
            )
        if text not in seen:
            seen.append(text)
    return "; ".join(seen)


def _validation_section(results: list[RunResult], configs, labels) -> list[str]:
    """Per problem: its resolution, and each planner's validation and effective margin."""
    rows = []
    for c in configs:
        in_config = [r for r in results if r.config == c]
        resolutions = sorted({r.resolution for r in in_config if r.resolution is not None})
        cells = []
        for lb in labels:
            runs = [r for r in in_config if r.label == lb]
            cells.append(_checked(runs) if runs else "-")
        res = ", ".join(f"{x:g}" for x in resolutions) or "not recorded"
        rows.append([c, res, *cells])
    return [
        "### Validation and effective security margin of each planner",
        "",
        "From the rows (`validation`, `resolution`, `security_margin`, `certified`): what "
        "each planner's edge checks kept. *Certified*: accepted edges are collision free "
        "between their samples too (continuous validation, or samples with a margin of at "
        "least ½·resolution·κ). Resolution and margins are in the problem's length unit.",
        "",
        *_md_table(["configuration", "resolution", *labels], rows),
    ]


def _load_line(results: list[RunResult]) -> str:
    loads = [json.loads(r.extra or "{}").get("load_at_start") for r in results]
    loads = [x for x in loads if x is not None]
    if not loads:
        return ""
    return (
        f"- Machine load (1-minute load average) at the start of the runs: median "
        f"{np.median(loads):.1f}, 90th percentile {np.percentile(loads, 90):.1f}, max "
        f"{max(loads):.1f} — the campaign alone accounts for about its number of concurrent "
        "runs; more means other processes shared the cores and times are inflated."
    )


def _headline(table, configs, irrt, peers) -> list[str]:
    rows = []
    for c in configs:
        mine = [table[(c, lb)] for lb in irrt if (c, lb) in table]
        theirs = [table[(c, lb)] for lb in peers if (c, lb) in table]
        if not mine or not theirs:
            continue
        best = min(mine, key=lambda x: (x.median_time, -x.success))
        medium = [x for x in mine if x.label.endswith(":medium")]
        rival = min(theirs, key=lambda x: (x.median_time, -x.success))
        if rival.censored:  # no peer solves half its runs: name the most successful one
            rival = max(theirs, key=lambda x: x.success)
            peer_text = (
                f"none solves half its runs (best: {rival.label}, {100 * rival.success:.0f} %)"
            )
        else:
            peer_text = f"{rival.label} {_seconds(rival)} s, {100 * rival.success:.0f} %"
        row = [c, f"{best.label} {_seconds(best)} s, {100 * best.success:.0f} %"]
        if medium:
            m = min(medium, key=lambda x: (x.median_time, -x.success))
            row.append(f"{m.label} {_seconds(m)} s, {100 * m.success:.0f} %")
        else:
            row.append("-")
        row += [peer_text, str(analysis.speedup(best, rival))]
        row.append(str(analysis.speedup(m, rival)) if medium else "-")
        rows.append(row)
    if not rows:
        return []
    header = [
        "configuration",
        "guided, best planner and user",
        "guided, medium user",
        "fastest peer",
        "ratio, best",
        "ratio, medium",
    ]
    return [
        "### In one table: the guided planners against the fastest peer",
        "",
        "Median time to solution (unsolved at the limit) and success rate of the best of the "
        "guided planners (IRRT, BiIRRT) with any user level, and with the medium user; the "
        "ratios are the peer's median ÷ theirs (> 1: the guided planner is faster).",
        "",
        *_md_table(header, rows),
    ]


def _key_ratios(results, table, configs, labels, irrt, peers) -> list[str]:
    out = ["## Key ratios", ""]
    out += _headline(table, configs, irrt, peers)
    out += [
        "### Collision checks per second: our RRT ÷ OMPL's RRT",
        "",
        "Total checks ÷ total planning time over all runs of the configuration, measured "
        "in this campaign. Our planners check all of a step's edges in batched calls, one "
        "sample per edge first, then 2, 4, … up to 32: an edge blocked at its k-th sample "
        "costs them at most 2k − 1 checks where OMPL (which stops at the first invalid "
        "state) pays k.",
        "",
    ]
    rows = []
    for c in configs:
        pairs = [("rrt", "ompl:RRT"), ("rrtconnect", "ompl:RRTConnect")]
        row = [c]
        for ours, peer in pairs:
            a, b = table.get((c, ours)), table.get((c, peer))
            row += [
                _kchecks(a.checks_per_second if a else None),
                _kchecks(b.checks_per_second if b else None),
                str(analysis.checks_ratio(table, c, ours, peer)),
            ]
        rows.append(row)
    out += _md_table(
        [
            "configuration",
            "rrt",
            "ompl:RRT",
            "**rrt ÷ ompl:RRT**",
            "rrtconnect",
            "ompl:RRTConnect",
            "rrtconnect ÷ ompl:RRTConnect",
        ],
        rows,
    )
    swept = analysis.swept_values(results)
    for problem, values in swept.items():
        parameter = analysis.sweep_parameter(results, problem)
        tested = sorted(set(values.values()))
        out += [
            f"### Narrowest `{parameter}` of `{problem}` solved in ≥ 90 % of runs",
            "",
            f"Tested: {', '.join(f'{v:g}' for v in tested)} (smaller is narrower). `none`: not "
            "even the widest.",
            "",
        ]
        rows = []
        for label in labels:
            best, points = analysis.narrowest(table, values, label)
            curve = ", ".join(f"{v:g}: {100 * s:.0f} %" for v, s in sorted(points, reverse=True))
            rows.append([label, "none" if best is None else f"**{best:g}**", curve])
        out += _md_table(["planner", f"narrowest {parameter}", "success per value"], rows)
    if irrt:
        out += [
            "### Time-to-solution ratios of IRRT against every peer",
            "",
            "Peer's median time ÷ IRRT's (unsolved runs at the limit): `3×` means IRRT "
            "solves 3 times faster, `0.5×` twice slower; `≥`: the peer's median is at the "
            "limit (a lower bound); `≤`: IRRT's is (an upper bound); `both unsolved`: both "
            "medians at the limit.",
            "",
        ]
        rows = []
        for c in configs:
            for level in irrt:
                mine = table.get((c, level))
                if mine is None:
                    continue
                row = [c, level, _seconds(mine)]
                for peer in peers:
                    other = table.get((c, peer))
                    row.append("-" if other is None else str(analysis.speedup(mine, other)))
                rows.append(row)
        out += _md_table(["configuration", "IRRT user", "IRRT median (s)", *peers], rows)
    return out


def _depth(run) -> str:
    """A penetration depth in its problem's unit, with the problem and ÷ its resolution."""
    ratio = f", {run.recheck_depth / run.resolution:.1f}× resolution" if run.resolution else ""
    return f"{run.recheck_depth:.3g} ({run.config}{ratio})"


def _recheck_section(results, table, configs, labels) -> list[str]:
    out = [
        "## Re-check of the returned paths",
        "",
        "Final paths (after each library's own shortcut / simplifier) re-checked densely "
        "without margin by hpp-irrt's checker: how many are collision free, how many graze "
        "an obstacle, and the deepest penetration found (in its problem's length unit, "
        "with the problem and the ratio to its resolution).",
        "",
    ]
    rows = []
    for label in labels:
        runs = [r for r in results if r.label == label and r.solved]
        collides = [r for r in runs if r.recheck == COLLIDES]
        # deepest relative to its problem's resolution: problems come in different units
        deepest = max(collides, key=lambda r: r.recheck_depth / (r.resolution or 1.0), default=None)
        bad = sorted({r.config for r in collides})
        rows.append(
            [
                label,
                str(len(runs)),
                str(len(runs) - len(collides)),
                f"{len(collides)} ({100 * len(collides) / len(runs):.0f} %)" if runs else "0",
                _depth(deepest) if deepest is not None else "-",
                ", ".join(bad) or "-",
            ]
        )
    out += _md_table(["planner", "paths", "collision free", "collide", "deepest", "where"], rows)
    other = sorted({r.recheck for r in results if r.solved} - {COLLIDES, "collision free"})
    if other:
        out += [f"Other verdicts: {', '.join(other)}.", ""]
    failures = [r for r in results if r.status in ("failed", "killed")]
    if failures:
        out += ["Failed or killed runs:", ""]
        out += _md_table(
            ["run", "status", "reason"],
            [[r.key, r.status, r.failure.replace("|", "/")[:160]] for r in failures[:30]],
        )
    return out


def _lengths_section(table, configs, labels) -> list[str]:
    out = [
        "## Median path length (after shortcut, hpp-irrt's metric)",
        "",
    ]
    rows = []
    for c in configs:
        row = [c]
        for label in labels:
            cell = table.get((c, label))
            row.append(
                "-" if cell is None or cell.median_length is None else f"{cell.median_length:.2f}"
            )
        rows.append(row)
    return out + _md_table(["configuration", *labels], rows)


def _device_section(results, irrt, concurrency: str) -> list[str]:
    if not irrt:
        return []
    rows = []
    for label in irrt:
        extras = [json.loads(r.extra or "{}") for r in results if r.label == label]
        rates = [e["loop_rate_hz"] for e in extras if e.get("loop_rate_hz")]
        p99 = [e["period_p99_ms"] for e in extras if e.get("period_p99_ms")]
        cpu = [e["loop_cpu_share"] for e in extras if e.get("loop_cpu_share")]
        rows.append(
            [
                label,
                str(len(rates)),
                f"{np.median(rates):.0f}" if rates else "-",
                f"{np.min(rates):.0f}" if rates else "-",
                f"{np.median(p99):.2f}" if p99 else "-",
                f"{np.median(cpu):.2f}" if cpu else "-",
            ]
        )
    return [
        "## IRRT: the simulated user's device loop",
        "",
        f"Target 1 kHz, in its own process while the planner runs ({concurrency}). "
        "CPU: the loop's own CPU time ÷ its duration, the share of a core it takes from the "
        "planners (`-`: not recorded by the runs' version).",
        "",
        *_md_table(
            [
                "IRRT user",
                "runs",
                "median rate (Hz)",
                "lowest rate (Hz)",
                "median p99 period (ms)",
                "median CPU (cores)",
            ],
            rows,
        ),
    ]


def _figures_section(figures: dict[str, Path], base: Path) -> list[str]:
    if not figures:
        return []
    out = ["## Plots", ""]
    for title, file in figures.items():
        out += [f"**{title}**", "", f"![{title}]({_rel(file, base)})", ""]
    return out


def _exports_section(folder: Path, base: Path, availability: Availability) -> list[str]:
    out = ["## Exports", ""]
    out.append(
        f"- Tidy table, one row per run: [`results.csv`]({_rel(folder / 'results.csv', base)})"
        + (
            f", [`results.parquet`]({_rel(folder / 'results.parquet', base)})"
            if (folder / "results.parquet").exists()
            else ""
        )
        + "."
    )
    logs = sorted((folder / "ompl").glob("*.log"))
    if logs:
        out.append(
            "- OMPL benchmark logs (one experiment per configuration): "
            + ", ".join(f"[`{f.name}`]({_rel(f, base)})" for f in logs)
            + "."
        )
    db = folder / "planner_arena.db"
    if db.exists():
        out.append(
            f"- Planner Arena database [`{db.name}`]({_rel(db, base)}), built from those logs by "
            "`ompl.tools.readBenchmarkLog`: upload it to http://plannerarena.org or open it "
            "with a local Planner Arena."
        )
    for planner, reason in availability.skipped.items():
        out.append(f"- **Skipped** `{planner}`: {reason}.")
    return out + [""]


def _cluster_section() -> list[str]:
    return [
        "## Running it elsewhere",
        "",
        "Install: `pip install -e '.[bench]'`; HPP in its own venv "
        "(`python -m venv hpp-venv && hpp-venv/bin/pip install hpp-python hpp-core`), passed "
        "as `--hpp-python hpp-venv/bin/python` (or `HPP_IRRT_HPP_PYTHON`). Runs execute on a "
        "Dask `LocalCluster` (one single-threaded worker per core) by default, `--executor "
        "local` for threads of the command's own process. On a cluster:",
        "",
        "```sh",
        "dask scheduler                                      # on one machine: tcp://HOST:8786",
        "dask worker tcp://HOST:8786 --nthreads 1 --nworkers $(nproc)   # on every machine",
        "hpp-irrt bench ... --scheduler tcp://HOST:8786      # same command, same results",
        "```",
        "",
        "Every worker machine needs hpp-irrt (and the HPP venv at the same path, or "
        "`HPP_IRRT_HPP_PYTHON` set in the workers' environment); results come back to the "
        "command's `--out` folder. Per-run results depend only on the run (seed, limits): "
        "with an iteration limit our planners give identical results on any executor.",
        "",
    ]
