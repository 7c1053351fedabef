import io

import numpy as np
import pytest

from hpp_irrt.devices import DeviceError
from hpp_irrt.devices.replay_device import ReplayDevice
from hpp_irrt.devices.simulated_user import SimulatedUser

from .conftest import se3, space_of


def log(n=5):
    t = np.arange(n) * 0.1
    Q = np.array([se3([0.1 * i, 0, 0]) for i in range(n)])
    return t, Q


def test_returns_the_latest_sample_then_none():
    t, Q = log()
    device = ReplayDevice.from_arrays(t, Q)
    assert device.nq == 7 and len(device) == 5 and device.duration == pytest.approx(0.4)
    assert device.read(-0.01) is None
    s = device.read(0.0)
    assert s.t == 0.0 and s.q[0] == 0.0
    assert device.read(0.05) is None  # nothing new
    s = device.read(0.25)  # skips 0.1, returns 0.2 with its recorded time
    assert s.t == pytest.approx(0.2) and s.q[0] == pytest.approx(0.2)
    assert device.read(0.1) is None  # going back gives nothing new
    assert device.read(10.0).q[0] == pytest.approx(0.4)
    assert device.read(11.0) is None and device.finished(11.0)
    device.start()  # rewinds
    assert device.read(0.0).t == 0.0


def test_equal_times_last_wins():
    device = ReplayDevice.from_arrays(np.array([0.0, 0.1, 0.1]), log(3)[1])
    assert device.read(0.1).q[0] == pytest.approx(0.2)


def test_replays_a_recorded_history_exactly():
    space = space_of("freeflyer")
    user = SimulatedUser(space, np.array([se3([0, 0, 0]), se3([0.3, 0.2, 0.1], [0, 0, 1])]))
    for t in np.arange(0, 3, 0.01):
        user.poll(t)
    buf = io.BytesIO()
    ReplayDevice.from_arrays(*user.history.arrays(), space).save(buf)
    buf.seek(0)
    replay = ReplayDevice.from_npz(buf, space)
    for t in np.arange(0, 3, 0.01):
        replay.poll(t)
    t0, q0 = user.history.arrays()
    t1, q1 = replay.history.arrays()
    np.testing.assert_array_equal(t0, t1)
    np.testing.assert_array_equal(q0, q1)


@pytest.mark.parametrize(
    "t, Q, match",
    [
        (np.array([0.0, 0.2, 0.1]), log(3)[1], r"non-decreasing: t\[2\]"),
        (np.zeros(0), np.zeros((0, 7)), "non-empty"),
        (np.array([0.0, 0.1]), log(3)[1], r"shape \(2, nq\)"),
        (np.array([0.0, np.nan]), log(2)[1], "NaN"),
        (np.array([0.0, 0.1]), np.array([se3([0, 0, 0]), [0, np.inf, 0, 0, 0, 0, 1]]), "NaN"),
    ],
)
def test_bad_logs_are_refused(t, Q, match):
    with pytest.raises(DeviceError, match=match):
        ReplayDevice.from_arrays(t, Q)


def test_log_from_another_problem_is_refused():
    t, Q = log()
    with pytest.raises(DeviceError, match="another problem"):
        ReplayDevice.from_arrays(t, Q, space_of("planar"))
    planar = np.array([[0.0, 0.0, 1.0, 0.0], [0.1, 0.0, 0.2, 0.1]])  # second: not unit
    with pytest.raises(DeviceError, match="configuration 1 has a rotation of norm"):
        ReplayDevice.from_arrays(np.array([0.0, 0.1]), planar, space_of("planar"))


def test_bad_files(tmp_path):
    t, Q = log()
    good = tmp_path / "log.npz"
    np.savez(good, t=t, q=Q)
    truncated = tmp_path / "truncated.npz"
    truncated.write_bytes(good.read_bytes()[:100])
    with pytest.raises(DeviceError, match="truncated"):
        ReplayDevice.from_npz(truncated)
    wrong = tmp_path / "wrong.npz"
    np.savez(wrong, times=t, q=Q)
    with pytest.raises(DeviceError, match="missing array.*t; it has times, q"):
        ReplayDevice.from_npz(wrong)
    with pytest.raises(DeviceError, match="no such replay file"):
        ReplayDevice.from_npz(tmp_path / "absent.npz")
    npy = tmp_path / "log.npy"
    np.save(npy, Q)
    with pytest.raises(DeviceError, match="not an .npz archive"):
        ReplayDevice.from_npz(npy)
    assert len(ReplayDevice.from_npz(good)) == 5
