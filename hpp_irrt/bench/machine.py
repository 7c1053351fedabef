"""The machine a campaign ran on, and the versions of everything that ran."""

from __future__ import annotations

import os
import platform
import socket
import subprocess
import sys
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

PACKAGES = ("hpp-irrt", "pin", "coal", "numpy", "ompl", "dask", "distributed", "pandas")


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def memory_gb() -> float | None:
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal"):
                return int(line.split()[1]) / 2**20
    except (OSError, ValueError):
        pass
    return None


def package_versions(packages: tuple[str, ...] = PACKAGES) -> dict[str, str]:
    out = {}
    for package in packages:
        try:
            out[package] = version(package)
        except PackageNotFoundError:
            out[package] = "not installed"
    return out


def git_commit(folder: Path | None = None) -> str:
    """The commit of the code that runs: ``$HPP_IRRT_COMMIT`` (a snapshot of the sources
    has no ``.git``), else ``git rev-parse`` of the checkout."""
    if os.environ.get("HPP_IRRT_COMMIT"):
        return os.environ["HPP_IRRT_COMMIT"]
    folder = folder or Path(__file__).resolve().parents[2]
    try:
        out = subprocess.run(
            ["git", "-C", str(folder), "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            timeout=10,
        )
    except (OSError, subprocess.TimeoutExpired):
        return "unknown"
    return out.stdout.strip() or "unknown"


def machine_info() -> dict[str, object]:
    """``nproc``, CPU model, memory, OS, Python and package versions, host, commit."""
    return {
        "host": socket.gethostname(),
        "nproc": os.cpu_count(),
        "cpu": cpu_model(),
        "memory_gb": memory_gb(),
        "os": platform.platform(),
        "python": sys.version.split()[0],
        "packages": package_versions(),
        "commit": git_commit(),
    }
