"""The verification tool of the shipped scenes (``scenes/tools/verify.py``), as a module."""

from __future__ import annotations

import importlib.util
import sys

import pytest

from hpp_irrt.resources import scenes_dir


@pytest.fixture(scope="session")
def verify():
    """``scenes/tools/verify.py`` (dense margin-free re-checks of references and guides)."""
    path = scenes_dir() / "tools" / "verify.py"
    spec = importlib.util.spec_from_file_location("scenes_verify", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up there
    spec.loader.exec_module(module)
    return module
