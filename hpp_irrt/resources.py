"""Where hpp-irrt finds its data: shipped robots and scenes, example-robot-data, the cache.

``robots/`` and ``scenes/`` sit at the top of the repository and are installed as the data
packages ``hpp_irrt.robots`` and ``hpp_irrt.scenes`` (see ``setup.py``) — siblings in both
layouts, so the relative paths in problem files hold — and both a
checkout and a normal ``pip install .`` find them through their import specs.
"""

from __future__ import annotations

import contextlib
import importlib.util
import os
import sys
from pathlib import Path

from .errors import ModelError

_REPO_ROOT = Path(__file__).resolve().parent.parent


def _data_dir(package: str, folder: str) -> Path:
    # The data packages have no __init__.py: they are namespace packages, whose
    # ``resources.files`` is a MultiplexedPath; their spec lists the real folders.
    try:
        spec = importlib.util.find_spec(package)
    except ModuleNotFoundError:
        spec = None
    for location in (spec.submodule_search_locations or []) if spec else []:
        path = Path(location)
        if path.is_dir():
            return path
    path = _REPO_ROOT / folder
    if path.is_dir():
        return path
    raise ModelError(f"hpp-irrt data folder {folder!r} not found (looked for {package} and {path})")


def robots_dir() -> Path:
    """Folder of the shipped robot URDFs (silencer, character bounding box, ...)."""
    return _data_dir("hpp_irrt.robots", "robots")


def scenes_dir() -> Path:
    """Folder of the shipped scene URDFs and problem files."""
    return _data_dir("hpp_irrt.scenes", "scenes")


def problems_dir() -> Path:
    """Folder of the shipped problem files (``<name>.toml``)."""
    return scenes_dir() / "problems"


def cmeel_share_dir() -> Path:
    """``<prefix>/cmeel.prefix/share``: where example-robot-data and other cmeel packages live."""
    candidates = [Path(p) / "cmeel.prefix" / "share" for p in sys.path if p]
    candidates.append(Path(sys.prefix) / "cmeel.prefix" / "share")
    for path in candidates:
        if (path / "example-robot-data").is_dir():
            return path
    raise ModelError(
        "example-robot-data not found: no cmeel.prefix/share/example-robot-data on sys.path; "
        "install it with `pip install example-robot-data`"
    )


def example_robot_data_dir() -> Path:
    """``.../share/example-robot-data/robots``: the example-robot-data models."""
    return cmeel_share_dir() / "example-robot-data" / "robots"


def package_dirs() -> list[str]:
    """Folders searched to resolve ``package://NAME/...`` URIs in URDFs.

    ``package://example-robot-data/...`` resolves under the cmeel share folder (the shipped
    files refer to their own meshes by relative paths). ``ROS_PACKAGE_PATH`` entries are
    appended, as ROS tools do.
    """
    dirs = [str(robots_dir()), str(scenes_dir())]
    with contextlib.suppress(ModelError):  # without example-robot-data, only our files
        dirs.insert(0, str(cmeel_share_dir()))
    dirs += [p for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
    return dirs


def cache_dir() -> Path:
    """Per-user cache (generated scenes, the gait library): ``$XDG_CACHE_HOME/hpp-irrt``."""
    base = os.environ.get("HPP_IRRT_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME", os.path.expanduser("~/.cache")), "hpp-irrt"
    )
    path = Path(base)
    path.mkdir(parents=True, exist_ok=True)
    return path
