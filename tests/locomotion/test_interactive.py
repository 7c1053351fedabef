"""The interactive locomotion planner (Algorithm 3) over scripted sessions in the apartment:
the played root is collision free (margin-free check every 1 cm of motion), the whole-body
motion is continuous across iteration boundaries, a target in a wall ends at the nearest
reachable free position, the user stopping ends standing, faults are reported."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from hpp_irrt.devices.base import Device, DeviceSample
from hpp_irrt.devices.errors import DeviceDisconnected
from hpp_irrt.devices.target_user import TargetUser
from hpp_irrt.errors import ConfigurationError, ProblemError
from hpp_irrt.locomotion.interactive import InteractiveLocomotion
from hpp_irrt.locomotion.metrics import stance_slip
from hpp_irrt.locomotion.root_path import point_displacements, samples_by_displacement
from hpp_irrt.locomotion.semi_interactive import walking_problem
from hpp_irrt.problem import load_problem
from hpp_irrt.validation.collision import CollisionChecker

#: room to room through doors D1, D4 and back through D3, with pauses; the fourth stop is
#: inside the dining table (the character goes to the nearest free position)
TOUR = np.array(
    [
        [0.6, 5.575],
        [2.85, 5.9],  # bedroom 1, in front of door D1
        [5.0, 6.2],  # living room, through D1
        [6.05, 2.5],  # along the dining table
        [4.8, 4.0],  # inside the dining table
        [8.0, 1.4],  # the study, through D4
    ]
)
HOLDS = [1.0, 1.5, 1.0, 2.0, 3.0, 5.0]


@pytest.fixture(scope="module")
def apartment():
    return walking_problem("apartment")


@pytest.fixture(scope="module")
def session60(apartment, library, human):
    """A 60 s scripted session (virtual clock)."""
    session = InteractiveLocomotion(
        apartment, _tour(apartment, library, human), seed=0, library=library, human=human
    )
    result = session.run(60.0)
    return session, result


def _tour(problem, library=None, human=None, stops=TOUR, holds=HOLDS) -> TargetUser:
    from hpp_irrt.locomotion.position_space import position_problem

    return TargetUser(position_problem(problem).space, stops, holds, speed=0.8, seed=0)


def _session(problem, device, library, human, **kwargs) -> InteractiveLocomotion:
    return InteractiveLocomotion(problem, device, seed=0, library=library, human=human, **kwargs)


def _standing(session: InteractiveLocomotion) -> None:
    """The last frames: no motion, both feet on the floor, the gait phase stopped."""
    tail = session.blocks[-1]
    assert np.abs(tail.controls).max() == 0.0
    assert tail.contacts.all()
    assert np.ptp(tail.phase) == 0.0
    assert session.time >= session.timeline.motion_end


# -- the 60 s session -----------------------------------------------------------------------


def test_session_walks_the_tour(session60):
    session, result = session60
    assert result.termination == "duration"
    assert result.duration >= 60.0
    # it followed the target from room to room (well over the 11 m of straight lines)
    assert result.distance > 12.0
    end = session.root[-1, :2]
    assert np.linalg.norm(end - TOUR[-1]) < 0.1, end
    kinds = {e.kind for e in result.events}
    assert "target in collision" in kinds


def test_played_root_is_collision_free_margin_free(session60, apartment):
    """Every piece of root trajectory played, sampled every 1 cm of robot-point motion, is
    collision free with no security margin (the box, the problem's robot)."""
    session, _ = session60
    checker = CollisionChecker(apartment.space, apartment.geometry_model, 0.0, 1)
    radius = apartment.radius
    checked = 0
    for piece, start, end in session.timeline.played(session.time):
        if end <= start:
            continue
        t0, t1 = start - piece.start, min(end - piece.start, piece.trajectory.duration)
        if t1 <= t0:
            continue
        times, poses = samples_by_displacement(
            lambda t, p=piece, a=t0: p.trajectory(a + t), t1 - t0, 0.01, radius
        )
        assert point_displacements(poses, radius).max() <= 0.01 + 1e-9
        q = piece.trajectory.configurations(t0 + times)
        hits = checker.collisions(q)
        assert not hits.any(), f"collision at t = {start + times[np.argmax(hits)]:.3f} s"
        checked += len(q)
    assert checked > 2000  # the walk was checked, densely
    # the frames played follow those pieces (at the frames, same poses)
    root = session.root
    frames = np.concatenate([b.times for b in session.blocks])
    body, _, _ = session.timeline.sample(frames[-30:])
    assert np.abs(body[:, :2] - root[-30:, :2]).max() < 1e-9


def test_whole_body_motion_is_continuous_across_iterations(session60, human):
    session, _ = session60
    Q = np.vstack([b.configurations for b in session.blocks])
    bounds = np.cumsum([len(b.times) for b in session.blocks])[:-1] - 1  # last frame of a block
    velocity = np.array([pin.difference(human.model, Q[k], Q[k + 1]) for k in range(len(Q) - 1)])
    steps = np.abs(velocity).max(axis=1)
    # no jump at an iteration boundary: a jump shows as a spike of every joint's change of
    # velocity on the frames around the boundary; there it is like inside the blocks (a
    # swing knee starting from rest is the gait's fastest moment, wherever it falls)
    change = np.abs(np.diff(velocity, axis=0)).max(axis=1)  # at frame k + 1
    around = np.unique(np.clip(np.concatenate([bounds - 1, bounds]), 0, change.size - 1))
    inside = np.setdiff1d(np.arange(change.size), around)
    assert change[around].max() <= 1.25 * change[inside].max()
    assert change[around].mean() <= 1.5 * change[inside].mean()
    assert steps.max() < 0.5  # 15 rad/s: no joint snaps
    # the root: speed within the gait limits, and its change from frame to frame bounded by
    # the acceleration limits, across boundaries too
    dt = 1.0 / session.fps
    root = session.root
    speed = np.linalg.norm(np.diff(root[:, :2], axis=0), axis=1) / dt
    assert speed.max() <= session.limits.forward_speed * 1.02
    accel = np.abs(np.diff(speed)) / dt
    assert accel[np.minimum(bounds, accel.size - 1)].max() <= 2.0 * max(
        session.limits.forward_acceleration, session.limits.centripetal_acceleration
    )
    # gait phase: continuous, never backwards, never faster than the quickest sample
    phase = np.concatenate([b.phase for b in session.blocks])
    dphase = np.diff(phase)
    assert dphase.min() >= 0.0
    fastest = 1.0 / session.library.period.min()
    assert dphase.max() <= fastest * dt * 1.01
    assert dphase[bounds].max() <= fastest * dt * 1.01


def test_stance_feet_do_not_slip(session60, human):
    session, _ = session60
    Q = np.vstack([b.configurations for b in session.blocks])
    contacts = np.vstack([b.contacts for b in session.blocks])
    slips = stance_slip(human, Q, contacts)
    assert len(slips) > 20
    assert max(s.slip for s in slips) < 0.01


def test_user_stopping_ends_standing(session60):
    session, _ = session60
    _standing(session)
    record = session.record()
    assert record["summary"]["iterations"] == len(session.iterations)
    assert len(record["root"]["t"]) == len(record["root"]["x"]) == len(session.root)
    assert {"t", "target", "goal", "status"} <= set(record["targets"])
    assert all("latency" in it for it in record["iterations"])


def test_target_in_a_wall_ends_at_the_nearest_reachable_free_position(apartment, library, human):
    """The target stops inside the wall between bedroom 1 and the living room, nearer to
    the bedroom's side: the character stands at the nearest free position, on that side."""
    target = np.array([3.46, 5.8])
    stops = np.array([apartment.q_start[:2], target])
    session = _session(apartment, _tour(apartment, stops=stops, holds=[0.5, 30.0]), library, human)
    session.run(12.0)
    _standing(session)
    position = session.position
    # brute force: the free position nearest to the target on a 1 cm grid around it
    u = np.arange(-0.6, 0.6, 0.01)
    grid = target + np.stack(np.meshgrid(u, u), -1).reshape(-1, 2)
    free = grid[position.checker.valid(grid)]
    nearest = free[np.argmin(np.linalg.norm(free - target, axis=1))]
    end = session.root[-1, :2]
    assert end[0] < 3.45  # the bedroom's side
    assert np.linalg.norm(end - nearest) < 0.03 + 0.015, (end, nearest)
    assert any(e.kind == "target in collision" for e in session.events)


def test_target_inside_an_obstacle_from_the_start(apartment, library, human):
    inside = np.array([1.5, 7.0])  # in the double bed
    device = _tour(apartment, stops=np.array([inside]), holds=[30.0])
    session = _session(apartment, device, library, human)
    session.run(8.0)
    goal = session.resolved.goal
    assert session.resolved.status == "in collision"
    assert session.position.checker.is_valid(goal)
    assert np.linalg.norm(session.root[-1, :2] - goal) < 0.05
    _standing(session)


# -- faults --------------------------------------------------------------------------------


class ScriptedDevice(Device):
    """Targets from a function of time; ``fault(t)`` may raise or return ``"silent"``."""

    name = "scripted"

    def __init__(self, target, fault=None) -> None:
        super().__init__(2)
        self.target, self.fault = target, fault

    def read(self, t):
        if self.fault is not None and self.fault(t) == "silent":
            return None
        return DeviceSample(t, np.asarray(self.target(t), dtype=float))


def _walking_east(t):
    return np.array([0.6 + min(t, 3.0) * 0.8, 5.6])


def test_a_disconnect_mid_walk_stops_the_character_standing_and_is_reported(
    apartment, library, human
):
    def fault(t):
        if t >= 2.6:
            raise DeviceDisconnected("unplugged")

    session = _session(apartment, ScriptedDevice(_walking_east, fault), library, human)
    result = session.run(30.0)
    assert result.termination == "disconnected"
    assert [e.kind for e in result.events].count("disconnected") == 1
    assert result.duration < 10.0  # it stopped soon after, standing
    _standing(session)
    assert result.distance > 0.5  # it was walking


def test_a_silent_device_stops_the_character(apartment, library, human):
    session = _session(
        apartment,
        ScriptedDevice(_walking_east, lambda t: "silent" if t > 2.0 else None),
        library,
        human,
    )
    result = session.run(8.0)
    assert "silent" in [e.kind for e in result.events]
    _standing(session)


def test_nan_targets_and_a_one_sample_jump_are_ignored(apartment, library, human):
    def target(t):
        if 1.0 <= t < 1.3:
            return [np.nan, 5.6]
        if abs(t - 2.0) < 1e-6:
            return [9.0, 1.0]  # across the map, for one sample
        return _walking_east(t)

    session = _session(apartment, ScriptedDevice(target), library, human)
    session.run(6.0)
    kinds = [e.kind for e in session.events]
    assert "bad target" in kinds
    messages = " ".join(e.message for e in session.events if e.kind == "target jump")
    assert "not confirmed" in messages
    assert session.root[:, 0].max() < 4.0  # it never went toward the glitch
    assert all(np.linalg.norm(x - [9.0, 1.0]) > 1.0 for _, x, _, _ in session.targets)


def test_a_confirmed_jump_is_followed(apartment, library, human):
    session = _session(
        apartment,
        ScriptedDevice(lambda t: [0.6, 5.575] if t < 1.0 else [2.8, 5.7]),
        library,
        human,
        options=None,
    )
    session.run(8.0)
    messages = " ".join(e.message for e in session.events if e.kind == "target jump")
    assert "accepted" in messages or not messages  # 2.2 m: a jump (max_jump 2 m)
    assert np.linalg.norm(session.root[-1, :2] - [2.8, 5.7]) < 0.05


def test_ctrl_c_keeps_what_was_played(apartment, library, human, tmp_path):
    def fault(t):
        if t >= 3.0:
            raise KeyboardInterrupt

    session = _session(apartment, ScriptedDevice(_walking_east, fault), library, human)
    result = session.run(30.0)
    assert result.termination == "KeyboardInterrupt"
    assert 2.8 <= result.duration <= 4.0
    record = session.record()
    assert record["summary"]["termination"] == "KeyboardInterrupt"
    assert session.save_json(tmp_path / "partial.json").stat().st_size > 1000


def test_a_character_starting_in_collision_is_refused(apartment, library, human):
    device = _tour(apartment, stops=np.array([[1.0, 4.85]]), holds=[1.0])
    with pytest.raises(ConfigurationError, match="start.*collision.*wardrobe"):
        _session(apartment, device, library, human, start=np.array([1.0, 4.85, 1.0, 0.0]))


def test_bad_problems_and_devices_are_refused(apartment, library, human):
    flat = load_problem("apartment_2d")
    with pytest.raises(ProblemError, match="planar"):
        _session(flat, _tour(apartment), library, human)
    wrong = ScriptedDevice(lambda t: [0.0, 0.0, 0.0])
    wrong.nq = 3
    with pytest.raises(ConfigurationError, match="positions"):
        _session(apartment, wrong, library, human)
    with pytest.raises(ConfigurationError, match="duration"):
        _session(apartment, _tour(apartment), library, human).run(0.0)
