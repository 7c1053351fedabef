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


def test_a_round_applies_every_disjoint_valid_shortcut_of_its_batched_call(monkeypatch):
    """The valid candidates of the call that found one were all checked: every one that
    overlaps no better one is applied, in one round. The path keeps its ends, gets shorter
    by exactly their gains, and stays valid."""
    from hpp_irrt.optimizers import RandomShortcutOptions

    problem = load_problem("apartment")
    path = make_planner("rrtconnect", problem, 1).solve(time_limit=30).path
    applied = []
    original = RandomShortcut._apply

    def record(self, path, links, s, chosen):
        applied.append([(float(s[k, 0]), float(s[k, 1]), float(links.length[k])) for k in chosen])
        return original(self, path, links, s, chosen)

    monkeypatch.setattr(RandomShortcut, "_apply", record)
    options = RandomShortcutOptions(rounds=1, batch_size=32, group=32, greedy=False)
    short = RandomShortcut(problem, options, 0).optimize(path)
    assert len(applied) == 1 and len(applied[0]) >= 2, applied  # several in one round
    cuts = applied[0]
    assert all(a[1] <= b[0] for a, b in zip(cuts, cuts[1:], strict=False))  # disjoint, ordered
    gain = sum((s1 - s0) - link for s0, s1, link in cuts)
    np.testing.assert_allclose(short.length, path.length - gain, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(short.waypoints[[0, -1]], path.waypoints[[0, -1]])
    assert problem.path_validation.validate(short.local_paths).valid.all()


def test_by_default_a_round_validates_all_its_candidates_in_one_batched_call(monkeypatch):
    """A validation call pays a fixed cost per round of its search whatever its number of
    edges: the default round makes one call for its whole batch (rounds that find nothing
    valid too), and the result is still collision free."""
    from hpp_irrt.optimizers import RandomShortcutOptions

    problem = load_problem("apartment")
    path = make_planner("rrtconnect", problem, 1).solve(time_limit=30).path
    validation = problem.path_validation
    calls = []
    original = type(validation).validate

    def counted(self, paths, *args, **kwargs):
        calls.append(len(paths))
        return original(self, paths, *args, **kwargs)

    monkeypatch.setattr(type(validation), "validate", counted)
    options = RandomShortcutOptions(rounds=5, greedy=False)
    assert options.group == options.batch_size
    short = RandomShortcut(problem, options, 0).optimize(path)
    assert 1 <= len(calls) <= options.rounds  # one call a round, at most
    assert short.length <= path.length
    monkeypatch.undo()
    assert problem.path_validation.validate(short.local_paths).valid.all()
