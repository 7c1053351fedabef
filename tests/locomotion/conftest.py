"""Fixtures of the locomotion tests: the human model, the default gait library (built once
per session in a temporary cache, not the user's), reference walks, and the checks shared
by several test files (distance to a polyline, body-frame limits)."""

from __future__ import annotations

import numpy as np
import pytest

from hpp_irrt.locomotion import (
    HumanModel,
    LocomotionController,
    LocomotionLimits,
    RootTrajectory,
    animate,
    load_or_build,
)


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


def distance_to_polyline(points: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Distance from each point to the polyline ``poly`` (zero-length segments allowed)."""
    a, b = poly[:-1], poly[1:]
    ab = b - a
    den = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-12)
    t = np.clip(np.einsum("pij,ij->pi", points[:, None] - a[None], ab) / den, 0, 1)
    proj = a[None] + t[..., None] * ab[None]
    return np.min(np.linalg.norm(points[:, None] - proj, axis=2), axis=1)


def check_limits(
    traj: RootTrajectory, limits: LocomotionLimits, tol: float = 1e-3, window: float = 0.0
) -> None:
    """Speeds at every 2 ms; accelerations instantaneous, or over ``window`` seconds."""
    t = np.arange(0.0, traj.duration - window, 2e-3)
    c = traj.controls(t)
    r = traj.control_rates(t) if window == 0 else (traj.controls(t + window) - c) / window
    assert c[:, 0].max() <= limits.forward_speed + tol
    assert c[:, 0].min() >= -limits.backward_speed - tol
    assert np.abs(c[:, 1]).max() <= limits.angular_speed + tol
    assert np.abs(c[:, 2]).max() <= limits.lateral_speed + tol
    assert np.abs(c[:, 0] * c[:, 1]).max() <= limits.centripetal_acceleration + tol
    assert np.abs(r[:, 0]).max() <= limits.forward_acceleration + tol
    assert np.abs(r[:, 1]).max() <= limits.angular_acceleration + tol
    assert np.abs(r[:, 2]).max() <= limits.lateral_acceleration + tol
