"""The hard silencer goes out by the top: no way out backwards under the car.

With the rear cross member 0.19 m above the workshop floor, plain RRT slid the silencer out
under it and the bumper, then up behind the car. Now the gap under the cross member is
thinner than the canister (0.14 m in every orientation): any configuration whose canister
centre is in that gap collides.
"""

from __future__ import annotations

import numpy as np

from hpp_irrt import load_problem


def _box(problem, name: str) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper corners of the scene's box ``name`` (placed without rotation)."""
    (obstacle,) = [g for g in problem.geometry_model.geometryObjects if g.name == name]
    centre, half = obstacle.placement.translation, obstacle.geometry.halfSide
    return centre - half, centre + half


def test_no_way_out_under_the_rear_cross_member():
    problem = load_problem("silencer_hard")
    member_low, member_high = _box(problem, "underbody_hard/rear_cross_member_0")
    ground_top = _box(problem, "underbody_hard/ground_0")[1][2]
    assert member_low[2] - ground_top < 0.14  # thinner than the canister
    rng = np.random.default_rng(0)
    n = 2000
    Q = problem.space.sample(rng, n)  # random orientations (Haar)
    # canister centres anywhere in the gap under the cross member, along its whole width
    Q[:, 0] = rng.uniform(member_low[0], member_high[0], n)
    Q[:, 1] = rng.uniform(-0.5, 0.5, n)
    Q[:, 2] = rng.uniform(ground_top, member_low[2], n)
    assert np.allclose(np.linalg.norm(Q[:, 3:7], axis=1), 1.0)
    assert problem.checker.collisions(Q).all()
    # ... while the same orientations are free in the open behind the car, so the test
    # would fail if the checker did not see the silencer
    Q[:, 0], Q[:, 1], Q[:, 2] = -1.45, 0.0, 0.75
    free = ~problem.checker.collisions(Q)
    assert free.mean() > 0.2
