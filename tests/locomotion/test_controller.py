"""ANIMATE: foot slip, feet on the floor, joint limits, continuity, sample reproduction,
standing start and stop, root on the path, clamping of out-of-range speeds."""

from __future__ import annotations

import logging

import numpy as np
import pinocchio as pin
import pytest

from hpp_irrt.locomotion import RootTrajectory, stance_slip
from hpp_irrt.locomotion.metrics import sole_points, stance_heights
from hpp_irrt.locomotion.root_path import integrate_twist, root_path_xytheta

from .conftest import distance_to_polyline

WALKS = ["straight", "turning", "side-step", "spot-turn"]


def mirror_velocity_limits(human) -> np.ndarray:
    """URDF velocity limits, each the larger of the joint's and its mirror's (human.urdf has
    2 rad/s on left_ankle_X but 6 rad/s on right_ankle_X)."""
    vl = human.model.velocityLimit[human.actuated_v].copy()
    names = human.actuated_names
    for i, n in enumerate(names):
        for a, b in (("left_", "right_"), ("right_", "left_")):
            if n.startswith(a) and n.replace(a, b, 1) in names:
                vl[i] = max(vl[i], vl[names.index(n.replace(a, b, 1))])
    return vl


@pytest.mark.parametrize("walk", WALKS)
def test_stance_foot_slip_below_1cm(walks, human, walk):
    anim = walks[walk]
    slips = stance_slip(human, anim.configurations, anim.contacts)
    assert len(slips) >= 4
    worst = max(s.slip for s in slips)
    assert worst < 0.01, f"{walk}: worst stance slip {worst * 1e3:.1f} mm"


@pytest.mark.parametrize("walk", WALKS)
def test_feet_on_the_floor(walks, human, walk):
    anim = walks[walk]
    pts = sole_points(human, anim.configurations)
    heights = stance_heights(anim.contacts, pts)
    assert np.abs(heights).max() < 2e-3  # stance feet touch the floor
    assert pts[..., 2].min() > -3e-3  # no foot goes through it


@pytest.mark.parametrize("walk", WALKS)
def test_feet_do_not_overlap(walks, human, walk):
    """Where both feet are near the floor, their heel-toe lines stay a foot's width apart."""
    anim = walks[walk]
    pts = sole_points(human, anim.configurations)  # (F, 2 feet, heel/toe, 3)
    s = np.linspace(0.0, 1.0, 8)[:, None, None]
    lines = pts[:, :, None, 0, :2] * (1 - s.T[..., None]) + pts[:, :, None, 1, :2] * s.T[..., None]
    d = np.linalg.norm(lines[:, 0, :, None] - lines[:, 1, None, :], axis=3).min(axis=(1, 2))
    low = (pts[..., 2].min(axis=2) < 0.04).all(axis=1)
    assert d[low].min() > 2 * human.foot.half_width, f"{walk}: feet {d[low].min():.3f} m apart"


@pytest.mark.parametrize("walk", WALKS)
def test_joint_limits(walks, human, walk):
    q = walks[walk].configurations[:, human.actuated_q]
    assert np.all(q >= human.joint_lower - 1e-9) and np.all(q <= human.joint_upper + 1e-9)


@pytest.mark.parametrize("walk", WALKS)
def test_motion_is_continuous(walks, human, walk):
    """No jump between frames, across gait cycles and changes of (v, ω, v_l): joints move
    slower than the URDF's velocity limits, the pelvis slower than 3 m/s and 4 rad/s."""
    anim = walks[walk]
    dt = 1.0 / anim.fps
    q = anim.configurations
    speed = np.abs(np.diff(q[:, human.actuated_q], axis=0)) / dt
    assert np.all(speed <= mirror_velocity_limits(human)), walk
    dv = np.array([pin.difference(human.model, q[k], q[k + 1])[:6] for k in range(len(q) - 1)])
    assert np.linalg.norm(dv[:, :3], axis=1).max() / dt < 3.0
    assert np.linalg.norm(dv[:, 3:], axis=1).max() / dt < 4.0
    # The walks do change their controls and cross many cycle boundaries.
    assert np.ptp(anim.controls, axis=0).max() > 0.25
    assert anim.phase[-1] - anim.phase[0] > 3


def test_varying_controls_stay_continuous(controller, human):
    """Speed up, turn, side-step and slow down within one timed trajectory."""
    t = np.linspace(0.0, 12.0, 1201)
    v = 1.2 * np.sin(np.pi * t / 12.0) ** 2
    w = 0.8 * np.sin(2 * np.pi * t / 6.0)
    vl = 0.25 * np.sin(2 * np.pi * t / 4.0) * np.sin(np.pi * t / 12.0)
    poses = np.zeros((t.size, 3))
    for k in range(1, t.size):  # integrate the body twist on SE(2)
        xi = np.array([v[k - 1], vl[k - 1], w[k - 1]])
        poses[k] = integrate_twist(poses[k - 1], xi, np.array([t[k] - t[k - 1]]))[0]
    anim = controller.animate(RootTrajectory.from_samples(t, poses))
    speed = np.abs(np.diff(anim.configurations[:, human.actuated_q], axis=0)) * anim.fps
    assert np.all(speed <= mirror_velocity_limits(human))
    slips = stance_slip(human, anim.configurations, anim.contacts)
    assert max(s.slip for s in slips) < 0.01


def test_reproduces_a_grid_sample(controller, library, human):
    """Held at a sample's control, the controller's frames are that sample's cycle (compared
    at the frames that fall on the sample's phase points, where no resampling is involved)."""
    c = np.array([1.0, 0.5, 0.0])
    t = np.linspace(0.0, 14.0, 1401)
    poses = integrate_twist(np.zeros(3), np.array([c[0], c[2], c[1]]), t)
    anim = controller.animate(RootTrajectory.from_samples(t, poses))
    sample = library.sample_at(c)
    mid = (anim.times > 5.0) & (anim.times < 9.0)
    assert np.allclose(anim.controls[mid], c, atol=1e-3)
    k = sample.joints.shape[0]
    x = (anim.phase[mid] % 1.0) * k
    on_grid = np.abs(x - np.round(x)) < 0.03
    assert on_grid.sum() >= 5
    kk = np.round(x[on_grid]).astype(int) % k
    got = anim.configurations[mid][on_grid]
    err = np.abs(got[:, human.actuated_q] - sample.joints[kk])
    assert err.max() < 0.01, f"largest joint difference {err.max():.4f} rad"
    assert np.array_equal(anim.contacts[mid][on_grid], sample.contacts[kk])


def test_starts_and_stops_standing(walks, library, human):
    standing = library.sample_at([0.0, 0.0, 0.0]).joints[0]
    for name, anim in walks.items():
        q = anim.configurations
        for frame in (0, -1):
            err = np.abs(q[frame, human.actuated_q] - standing).max()
            assert err < 5e-3, f"{name}: frame {frame} is {err:.4f} rad from standing"
        assert anim.contacts[-1].all() and anim.contacts[0].all()
        assert np.allclose(anim.controls[-1], 0.0)
        # The last footsteps of both feet are side by side next to the final root pose.
        last = {s.foot: s for s in anim.footsteps}
        x, y, th = anim.root[-1]
        c, s = np.cos(th), np.sin(th)
        side = [(-s * (last[f].x - x) + c * (last[f].y - y)) for f in (0, 1)]
        ahead = [(c * (last[f].x - x) + s * (last[f].y - y)) for f in (0, 1)]
        assert side[0] > 0.05 and side[1] < -0.05, name
        assert max(abs(a) for a in ahead) < 0.02, name


@pytest.mark.parametrize("walk", WALKS)
def test_root_stays_on_the_path(walks, reference_paths, walk):
    anim = walks[walk]
    # Straight geodesics of R² × SO(2) between waypoints: the waypoints' polyline in (x, y).
    dense = root_path_xytheta(reference_paths[walk])[:, :2]
    assert distance_to_polyline(anim.root[:, :2], dense).max() < 0.01
    pelvis = anim.configurations[:, :2]
    assert distance_to_polyline(pelvis, dense).max() < 0.08  # sway and pelvis offsets only


@pytest.mark.parametrize("walk", ["straight", "turning"])
def test_body_faces_the_walking_direction(walks, walk):
    anim = walks[walk]
    moving = np.linalg.norm(anim.controls[:, [0, 2]], axis=1) > 0.5
    # Pelvis forward axis = model x axis of the root quaternion.
    quat = anim.configurations[moving, 3:7]
    fwd = np.array([pin.Quaternion(*qq[[3, 0, 1, 2]]).toRotationMatrix()[:, 0] for qq in quat])
    yaw = np.arctan2(fwd[:, 1], fwd[:, 0])
    diff = np.angle(np.exp(1j * (yaw - anim.root[moving, 2])))
    assert np.abs(diff).max() < 0.25


def test_legs_alternate(walks):
    anim = walks["straight"]
    assert anim.contacts.any(axis=1).all()  # never both feet in the air (walking)
    feet = [s.foot for s in anim.footsteps]
    assert all(a != b for a, b in zip(feet[:-1], feet[1:], strict=True))
    assert len(feet) >= 8


def test_out_of_range_speeds_are_clamped(controller, human, caplog):
    t = np.linspace(0.0, 4.0, 81)
    poses = np.column_stack([2.5 * t, 0 * t, 0 * t])  # 2.5 m/s: beyond the 1.5 m/s samples
    with caplog.at_level(logging.WARNING):
        anim = controller.animate(RootTrajectory.from_samples(t, poses))
    assert "beyond the gait library's range" in caplog.text
    q = anim.configurations[:, human.actuated_q]
    assert np.isfinite(anim.configurations).all()
    assert np.all(q >= human.joint_lower - 1e-9) and np.all(q <= human.joint_upper + 1e-9)


def test_configuration_between_frames(walks, human):
    anim = walks["straight"]
    k = 40
    assert np.allclose(anim.configuration(anim.times[k]), anim.configurations[k])
    mid = anim.configuration(0.5 * (anim.times[k] + anim.times[k + 1]))
    d0 = pin.difference(human.model, anim.configurations[k], mid)
    d1 = pin.difference(human.model, mid, anim.configurations[k + 1])
    assert np.allclose(d0, d1, atol=1e-9)
