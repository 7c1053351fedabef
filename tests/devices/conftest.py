"""Configuration spaces built in code for the device tests (no problem files needed)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from hpp_irrt.model import make_root_joint
from hpp_irrt.spaces.configuration_space import ConfigurationSpace


def space_of(kind: str, bound: float = 1.0, weight: float = 0.2) -> ConfigurationSpace:
    """A bare root joint of ``kind`` with translations bounded by ±``bound`` (m)."""
    model = pin.Model()
    model.addJoint(0, make_root_joint(kind), pin.SE3.Identity(), "root")
    return ConfigurationSpace(model, -bound * np.ones(model.nq), bound * np.ones(model.nq), weight)


def se3(xyz, rpy=(0.0, 0.0, 0.0)) -> np.ndarray:
    return pin.SE3ToXYZQUAT(
        pin.SE3(pin.rpy.rpyToMatrix(np.asarray(rpy, float)), np.asarray(xyz, float))
    )


@pytest.fixture
def ff() -> ConfigurationSpace:
    return space_of("freeflyer")


@pytest.fixture
def guide() -> np.ndarray:
    """Three free-flyer waypoints with rotations (an L-shaped path)."""
    return np.array(
        [
            se3([-0.6, 0.4, 0.3]),
            se3([0.0, 0.4, 0.0], [0.0, 0.0, 1.2]),
            se3([0.5, -0.4, -0.3], [0.4, -0.3, 2.0]),
        ]
    )
