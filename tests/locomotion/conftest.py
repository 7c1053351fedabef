"""Fixtures of the locomotion tests: the human model, the default gait library (built once
per session in a temporary cache, not the user's) and three reference walks."""

from __future__ import annotations

import numpy as np
import pytest

from hpp_irrt.locomotion import HumanModel, LocomotionController, animate, load_or_build


@pytest.fixture(scope="session")
def human() -> HumanModel:
    return HumanModel()


@pytest.fixture(scope="session")
def library_file(tmp_path_factory):
    return tmp_path_factory.mktemp("gait") / "gait-library.npz"


@pytest.fixture(scope="session")
def library(human, library_file):
    return load_or_build(human=human, cache=library_file)


@pytest.fixture(scope="session")
def controller(library, human) -> LocomotionController:
    return LocomotionController(library, human)


def straight_path() -> np.ndarray:
    u = np.linspace(0.0, 1.0, 40)
    return np.column_stack([6.0 * u, np.zeros_like(u), np.zeros_like(u)])


def turning_path() -> np.ndarray:
    """A half circle of radius 2 m, heading along the tangent, then a tighter quarter turn."""
    a = np.linspace(0.0, np.pi, 60)
    half = np.column_stack([2.0 * np.sin(a), 2.0 - 2.0 * np.cos(a), a])
    b = np.linspace(0.0, np.pi / 2, 30)[1:]
    quarter = np.column_stack([-1.0 * np.sin(b), 4.0 - 1.0 * (1.0 - np.cos(b)), np.pi + b])
    return np.vstack([half, quarter])


def side_step_path() -> np.ndarray:
    """Side steps to the left (heading +x, moving +y), then back to the right."""
    u = np.linspace(0.0, 1.0, 30)
    left = np.column_stack([np.zeros_like(u), 1.5 * u, np.zeros_like(u)])
    return left


def spot_turn_path() -> np.ndarray:
    """A half turn on the spot."""
    u = np.linspace(0.0, 1.0, 20)
    return np.column_stack([np.zeros_like(u), np.zeros_like(u), np.pi * u])


@pytest.fixture(scope="session")
def reference_paths() -> dict[str, np.ndarray]:
    """Root paths (x, y, θ) of the reference walks."""
    return {
        "straight": straight_path(),
        "turning": turning_path(),
        "side-step": side_step_path(),
        "spot-turn": spot_turn_path(),
    }


@pytest.fixture(scope="session")
def walks(controller, reference_paths):
    """The reference animations: straight, turning, side-stepping, turning on the spot."""
    return {name: animate(path, controller=controller) for name, path in reference_paths.items()}
