"""Figures of a campaign (matplotlib, Agg backend): PNG files in ``DIR/plots``.

- ``cdf_<config>.png``: share of runs solved by time t (success vs time), per planner;
- ``times_<config>.png``: box plots of time to solution per planner (unsolved at the limit);
- ``success_vs_<parameter>.png``: success rate vs the swept parameter (e.g. hole size);
- ``dexterity.png``: IRRT's median time to solution per simulated-user level.
"""

from __future__ import annotations

import logging
import re
from pathlib import Path

import numpy as np

from . import analysis
from .results import RunResult

log = logging.getLogger(__name__)


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name)


def _colors(labels: list[str]) -> dict[str, tuple]:
    import matplotlib

    cmap = matplotlib.colormaps["tab10"]
    return {label: cmap(i % 10) for i, label in enumerate(labels)}


def _style(label: str) -> dict:
    """Line style by library (IRRT thick, ours solid, OMPL dashed, HPP dotted)."""
    if label.startswith("irrt"):
        return {"ls": "-", "lw": 2.4}
    if label.startswith("ompl:"):
        return {"ls": "--", "lw": 1.4}
    if label.startswith("hpp:"):
        return {"ls": ":", "lw": 1.8}
    return {"ls": "-", "lw": 1.2}


MARKERS = "os^vD<>pXh"


def make_plots(results: list[RunResult], folder: str | Path) -> dict[str, Path]:
    """Write every figure; returns {title: file}."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        log.warning("no plots: pip install matplotlib")
        return {}
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    labels = analysis.labels_in_order(results)
    colors = _colors(labels)
    configs = analysis.configs_in_order(results)
    groups = analysis.group(results)
    table = analysis.cells(results)
    figures: dict[str, Path] = {}

    for config in configs:
        fig, ax = plt.subplots(figsize=(8.5, 4.2))
        limit = 0.0
        for label in labels:
            runs = groups.get((config, label))
            if not runs:
                continue
            limit = max(limit, max(r.time_limit for r in runs))
            times = np.sort([r.time for r in runs if r.solved and r.time is not None])
            t = np.r_[0.0, times, runs[0].time_limit]
            share = np.r_[0.0, np.arange(1, len(times) + 1), len(times)] / len(runs)
            ax.step(t, share, where="post", label=label, color=colors[label], **_style(label))
        ax.set_xscale("symlog", linthresh=0.1)
        ax.set_xlim(0, limit)
        ax.set_ylim(0, 1.02)
        ax.set_xlabel("time (s)")
        ax.set_ylabel("share of runs solved")
        ax.set_title(f"{config}: success vs time")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
        fig.tight_layout()
        file = folder / f"cdf_{_safe(config)}.png"
        fig.savefig(file, dpi=110)
        plt.close(fig)
        figures[f"success vs time, {config}"] = file

        fig, ax = plt.subplots(figsize=(7, 4.2))
        present = [label for label in labels if (config, label) in groups]
        data = [[analysis.censored_time(r) for r in groups[(config, lb)]] for lb in present]
        ax.boxplot(data, showfliers=True)
        ax.set_xticks(range(1, len(present) + 1), present, rotation=35, ha="right", fontsize=8)
        ax.set_yscale("log")
        ax.axhline(limit, color="gray", ls="--", lw=0.8, label="time limit")
        ax.set_ylabel("time to solution (s; unsolved at the limit)")
        ax.set_title(f"{config}: time to solution")
        ax.grid(alpha=0.3, axis="y")
        fig.tight_layout()
        file = folder / f"times_{_safe(config)}.png"
        fig.savefig(file, dpi=110)
        plt.close(fig)
        figures[f"time to solution, {config}"] = file

    for problem, values in analysis.swept_values(results).items():
        parameter = analysis.sweep_parameter(results, problem) or "value"
        fig, ax = plt.subplots(figsize=(8.5, 4.2))
        # equal curves are kept apart by shifting each planner's points sideways (by at most
        # a fifth of the spacing of the values), never up or down: the rates are exact
        grid = sorted(set(values.values()))
        spacing = float(np.min(np.diff(grid))) if len(grid) > 1 else 1.0
        for i, label in enumerate(labels):
            _, points = analysis.narrowest(table, values, label)
            if points:
                x, y = zip(*points, strict=True)
                dodge = 0.4 * spacing * (i - (len(labels) - 1) / 2) / max(len(labels), 1)
                ax.plot(
                    np.asarray(x, dtype=float) + dodge,
                    y,
                    marker=MARKERS[i % len(MARKERS)],
                    label=label,
                    color=colors[label],
                    **_style(label),
                )
        ax.axhline(analysis.SUCCESS_THRESHOLD, color="gray", ls="--", lw=0.8)
        ax.invert_xaxis()  # narrower to the right
        ax.set_xticks(grid)
        ax.set_xlabel(f"{parameter} (narrower →; points shifted sideways to keep them apart)")
        ax.set_ylabel("success rate")
        ax.set_ylim(-0.02, 1.02)
        ax.set_title(f"{problem}: success vs {parameter}")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
        fig.tight_layout()
        file = folder / f"success_vs_{_safe(parameter)}.png"
        fig.savefig(file, dpi=110)
        plt.close(fig)
        figures[f"success vs {parameter}, {problem}"] = file

    irrt = [label for label in labels if label.startswith(("irrt:", "birrt:"))]
    if irrt:
        fig, ax = plt.subplots(figsize=(7, 4.2))
        width = 0.8 / len(irrt)
        x = np.arange(len(configs))
        for i, label in enumerate(irrt):
            medians = [
                table[(c, label)].median_time if (c, label) in table else np.nan for c in configs
            ]
            ax.bar(x + i * width, medians, width, label=label, color=colors[label])
        ax.set_xticks(x + width * (len(irrt) - 1) / 2, configs, rotation=20, ha="right", fontsize=8)
        ax.set_yscale("log")
        ax.set_ylabel("median time to solution (s)")
        ax.set_title("IRRT: effect of the simulated user's dexterity")
        ax.grid(alpha=0.3, axis="y")
        ax.legend(fontsize=8)
        fig.tight_layout()
        file = folder / "dexterity.png"
        fig.savefig(file, dpi=110)
        plt.close(fig)
        figures["IRRT: effect of dexterity"] = file
    return figures
