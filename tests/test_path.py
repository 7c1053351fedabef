import numpy as np
import pytest

from hpp_irrt.steering.path import Path


def test_eval_length_extract_derivative(hole):
    space = hole.space
    waypoints = np.array([hole.q_start, [0, 0, 0, 0, 0, 0, 1], hole.q_goal])
    path = Path(space, waypoints)
    lengths = [
        space.distance(waypoints[0], waypoints[1]),
        space.distance(waypoints[1], waypoints[2]),
    ]
    assert path.length == pytest.approx(sum(lengths))
    np.testing.assert_allclose(path.eval(0.0), waypoints[0])
    np.testing.assert_allclose(path.eval(path.length), waypoints[2], atol=1e-12)
    np.testing.assert_allclose(path.eval(lengths[0]), waypoints[1], atol=1e-12)
    np.testing.assert_allclose(
        path.eval(lengths[0] / 2), space.interpolate(waypoints[0], waypoints[1], 0.5), atol=1e-12
    )
    part = path.extract(0.2, lengths[0] + 0.3)
    assert part.length == pytest.approx(lengths[0] + 0.1)
    np.testing.assert_allclose(part.eval(0.0), path.eval(0.2), atol=1e-12)
    d = path.derivative(0.1)
    assert space.norm(d) == pytest.approx(1.0)
    h = 1e-6
    np.testing.assert_allclose(
        space.difference(path.eval(0.1), path.eval(0.1 + h)) / h, d, atol=1e-5
    )
    dense = path.sample(0.01)
    assert (
        max(space.distance(a, b) for a, b in zip(dense[:-1], dense[1:], strict=True))
        <= 0.01 + 1e-12
    )
    assert path.reversed().eval(0.0) == pytest.approx(waypoints[2])


def test_single_waypoint_path(hole):
    path = Path(hole.space, hole.q_start[None, :])
    assert path.length == 0 and np.allclose(path.eval(1.0), hole.q_start)
