"""The semi-interactive planner (Algorithm 2) end to end: a simulated user guides IRRT on the
walking box, the shortcut keeps Bézier curves, the walk follows them collision free."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hpp_irrt import CollisionChecker, ProblemError, make_device
from hpp_irrt.devices.simulated_user import DEXTERITIES
from hpp_irrt.locomotion import LocomotionLimits
from hpp_irrt.locomotion.root_path import samples_by_displacement, to_planar
from hpp_irrt.locomotion.semi_interactive import (
    SemiInteractivePlanner,
    walking_parts,
    walking_problem,
)

#: a user who follows the apartment's guide at a brisk walk (the apartment is 10 m across)
BRISK = dataclasses.replace(DEXTERITIES["expert"], name="brisk", speed=1.0)


@pytest.fixture(scope="module")
def walker():
    problem = walking_problem("apartment")
    problem.checker.threads = 1
    return problem


def test_walking_parts_come_from_the_gait_limits():
    steering, distance = walking_parts(LocomotionLimits())
    assert steering["kind"] == "bezier" and distance["kind"] == "forward"
    assert steering["max_curvature"] == pytest.approx(1.0 / 0.75)
    assert (distance["rotation_weight"], distance["backward"], distance["lateral"]) == (
        pytest.approx(1.5),
        pytest.approx(3.0),
        pytest.approx(5.0),
    )
    slow = walking_parts(LocomotionLimits(forward_speed=1.0, angular_speed=2.0))[0]
    assert slow["max_curvature"] == pytest.approx(4.0)


def test_a_locomotion_problem_must_be_planar():
    with pytest.raises(ProblemError, match="planar root"):
        walking_problem("apartment_2d")


@pytest.mark.parametrize("seed", [0, 3])
def test_a_guided_walk_is_collision_free_and_walks_forward(walker, library, human, seed):
    device = make_device("simulated", walker, dexterity=BRISK, seed=seed)
    planner = SemiInteractivePlanner(walker, device, seed=seed, library=library, human=human)
    result = planner.run(time_limit=180.0)
    assert result.solved, f"seed {seed}: not solved"
    assert result.path.kind == "bezier" and result.session.solution.path.kind == "bezier"
    trajectory, animation = result.trajectory, result.animation
    # the played root, margin-free, every centimetre of robot-point motion
    free = CollisionChecker(walker.space, walker.geometry_model, 0.0)
    times, poses = samples_by_displacement(trajectory, trajectory.duration, 0.01, walker.radius)
    assert not free.collisions(to_planar(poses)).any()
    # the animated heading is the planned one
    planned = result.path.eval_many(trajectory.path_parameter(animation.times))
    error = np.abs(walker.space.differences(planned, to_planar(animation.root))[:, 2])
    assert np.degrees(error.max()) < 1.0
    # mostly forward: backward pieces are dearer, and sideways steps do not exist here
    local = result.path.local_paths
    assert local.length[local.direction < 0].sum() < 0.2 * result.path.length
    assert len(result.session.planner.events) > 0  # the user guided it
