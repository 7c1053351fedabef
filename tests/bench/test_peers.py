"""The peers' problems are ours: OMPL's resolution, metric and states; HPP's job and run."""

from __future__ import annotations

import json
import math
import os

import numpy as np
import pinocchio as pin
import pytest

from hpp_irrt.bench.execute import execute_run
from hpp_irrt.bench.peers import hpp_peer
from hpp_irrt.bench.spec import PlannerId, ProblemConfig, RunSpec
from hpp_irrt.problem import load_problem

from .conftest import assert_solved_on_the_problem


@pytest.fixture(scope="module")
def ompl_problem():
    pytest.importorskip("ompl.geometric")
    from hpp_irrt.bench.peers.ompl_peer import OmplProblem

    return OmplProblem(load_problem("easy"))


def _q(xyz, angle=0.0):
    quat = pin.Quaternion(pin.utils.rotate("z", angle)).coeffs()
    return np.r_[xyz, quat]


def test_ompl_states_are_our_configurations(ompl_problem):
    q = _q([0.1, -0.2, 0.3], 0.7)
    np.testing.assert_allclose(ompl_problem.configuration(ompl_problem.state(q)), q)


def test_ompl_resolution_and_metric_are_ours(ompl_problem):
    p = ompl_problem.problem
    space = ompl_problem.space
    ompl_problem.setup.setup()  # OMPL sizes the segments in setup (solve() calls it)
    a, b = ompl_problem.state(_q([0, 0, 0])), ompl_problem.state(_q([1, 0, 0]))
    assert space.validSegmentCount(a, b) == round(1.0 / p.resolution)
    c = ompl_problem.state(_q([0, 0, 0], 1.0))
    expected = p.rotation_weight * 1.0 / p.resolution  # w·θ / resolution
    assert abs(space.validSegmentCount(a, c) - expected) <= 1
    assert space.distance(a, c) == pytest.approx(p.rotation_weight * 1.0)
    assert space.distance(a, b) == pytest.approx(p.space.distance(_q([0, 0, 0]), _q([1, 0, 0])))


def test_ompl_checker_uses_the_security_margin(ompl_problem):
    margins = {r.security_margin for r in ompl_problem.geometry_data.collisionRequests}
    assert margins == {ompl_problem.problem.security_margin}


def test_hpp_job_inflates_the_robot_by_the_margin(tmp_path):
    problem = load_problem("easy")
    job = json.loads(hpp_peer.write_job(problem, tmp_path, "BiRRTPlanner", 3, 5.0).read_text())
    text = (tmp_path / "robot.urdf").read_text()
    side = 0.2 + 2 * problem.security_margin
    assert f'size="{side:.9g} {side:.9g} {side:.9g}"' in text
    assert job["seed"] == 3 and job["step"] == problem.resolution
    assert job["start"] == problem.q_start.tolist()


def test_hpp_missing_is_reported_with_what_to_install(monkeypatch):
    monkeypatch.delenv(hpp_peer.ENV_VAR, raising=False)
    ok, reason = hpp_peer.available(hpp_peer.interpreter(None))
    assert not ok and "--hpp-python" in reason
    ok, reason = hpp_peer.available("/nonexistent/python")
    assert not ok and "does not exist" in reason


@pytest.mark.skipif(
    not os.environ.get(hpp_peer.ENV_VAR), reason="no HPP venv ($HPP_IRRT_HPP_PYTHON)"
)
def test_hpp_run_on_the_same_problem():
    spec = RunSpec(ProblemConfig("easy"), PlannerId("hpp", "DiffusingPlanner"), 0, 10.0)
    row = execute_run(spec.to_dict(), {})
    assert_solved_on_the_problem(row)
    assert math.isfinite(row["path_length"])
