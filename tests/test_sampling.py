"""Guided samples: mean shifted along Fr, ellipsoid stretched along Fr; uniform fraction ≈ β."""

import numpy as np
import pytest

from hpp_irrt import IRRT, load_problem
from hpp_irrt.interaction import UserState
from hpp_irrt.planners.irrt import IRRTOptions
from hpp_irrt.sampling import SamplingOptions, guided_samples


def test_mean_shift_and_stretch_along_fr():
    problem = load_problem("easy")
    space = problem.space
    q_user = np.array([0.0, 0, 0, 0, 0, 0, 1])
    fr = np.array([0.3, 0.0, 0.0, 0.0, 0.0, 0.0])
    options = SamplingOptions(sigma=0.05, stretch=1.0, gain=1.0)
    Q = guided_samples(space, np.random.default_rng(0), q_user, fr, 20000, options)
    V = space.differences(np.repeat(q_user[None, :], len(Q), 0), Q)
    np.testing.assert_allclose(V.mean(0)[:3], [0.3, 0, 0], atol=0.005)
    spread = V.std(0)
    assert spread[0] == pytest.approx(np.hypot(0.05, 0.3), rel=0.05)  # σ∥ along Fr
    assert spread[1] == pytest.approx(0.05, rel=0.05) and spread[2] == pytest.approx(0.05, rel=0.05)
    # rotations spread by σ⊥ / w (metric units)
    assert spread[3] == pytest.approx(0.05 / space.rotation_weight, rel=0.05)


def test_uniform_fraction_is_beta():
    problem = load_problem("easy")
    beta = 0.3
    planner = IRRT(
        problem,
        IRRTOptions(goal_bias=0.0, sampling=SamplingOptions(uniform_fraction=beta, sigma=0.01)),
        seed=0,
    )
    planner.start_solve()
    q_user = np.array([0.5, 0.5, 0.5, 0, 0, 0, 1])
    planner.guidance.state = UserState(0.0, q_user, q_user, activity=1.0)
    Q = planner.sample(20000)
    near = np.linalg.norm(Q[:, :3] - q_user[:3], axis=1) < 0.06
    # uniform samples land that close with probability ~(4/3 π 0.06³)/8 ≈ 1e-4: negligible
    assert 1 - near.mean() == pytest.approx(beta, abs=0.015)


def test_activity_scales_the_guided_share():
    problem = load_problem("easy")
    planner = IRRT(
        problem,
        IRRTOptions(goal_bias=0.0, sampling=SamplingOptions(uniform_fraction=0.0, sigma=0.01)),
        seed=0,
    )
    planner.start_solve()
    q_user = np.array([0.5, 0.5, 0.5, 0, 0, 0, 1])
    planner.guidance.state = UserState(0.0, q_user, q_user, activity=0.25)
    Q = planner.sample(20000)
    near = np.linalg.norm(Q[:, :3] - q_user[:3], axis=1) < 0.06
    assert near.mean() == pytest.approx(0.25, abs=0.015)


def test_samples_are_clipped_to_bounds():
    problem = load_problem("easy")
    q_user = np.array([0.99, 0.99, 0.99, 0, 0, 0, 1])
    Q = guided_samples(
        problem.space,
        np.random.default_rng(1),
        q_user,
        np.full(6, 0.5),
        1000,
        SamplingOptions(sigma=0.3),
    )
    assert problem.space.within_bounds(Q).all()


def test_sampling_options_are_validated():
    with pytest.raises(ValueError, match="beta"):
        SamplingOptions(uniform_fraction=-0.1)
    with pytest.raises(ValueError, match="sigma"):
        SamplingOptions(sigma=0)
