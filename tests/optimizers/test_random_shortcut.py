"""The greedy pass of the random shortcut: the farthest valid waypoint from each kept one."""

from __future__ import annotations

import numpy as np

from hpp_irrt import load_problem
from hpp_irrt.optimizers import RandomShortcut
from hpp_irrt.run import make_planner


def test_greedy_jumps_to_the_farthest_valid_waypoint_with_fewer_checks_than_all():
    problem = load_problem("apartment")
    path = make_planner("rrtconnect", problem, 1).solve(time_limit=30).path
    assert path is not None and len(path) > 10
    checker = problem.checker.stats
    checks = checker.checks
    greedy = RandomShortcut(problem, None, 0).greedy(path)
    spent = checker.checks - checks
    # reference: from each kept waypoint, validate the links to *every* later one
    waypoints, cumulative = path.waypoints, path.cumulative
    space, steering, validation = problem.space, problem.steering, problem.path_validation
    i, kept, reference = 0, [waypoints[0]], 0
    while i < len(waypoints) - 1:
        later = np.arange(i + 2, len(waypoints))
        j = i + 1
        if later.size:
            links, _ = steering.steer(
                np.repeat(waypoints[i : i + 1], later.size, 0), waypoints[later]
            )
            shorter = links.length < cumulative[later] - cumulative[i] - 1e-6
            before = checker.checks
            valid = validation.validate(links).valid & shorter
            reference += checker.checks - before
            if valid.any():
                j = int(later[np.flatnonzero(valid)[-1]])
        kept.append(waypoints[j])
        i = j
    np.testing.assert_allclose(greedy.waypoints[[0, -1]], path.waypoints[[0, -1]])
    kept = np.array(kept)
    assert all(np.min([space.distance(q, w) for w in greedy.waypoints]) < 1e-9 for q in kept)
    assert greedy.length <= path.length
    assert spent < reference
