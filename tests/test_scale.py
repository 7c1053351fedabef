"""The interaction scale: a problem ×100 gives the same human-pace behaviour in normalised
units (SPEC §3), its [guide] overrides, and refusals of bad ones."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from hpp_irrt import DeviceLoopOptions, Problem, load_problem, load_robot, load_scene, make_device
from hpp_irrt.devices import DEXTERITIES
from hpp_irrt.errors import ProblemError
from hpp_irrt.resources import problems_dir, robots_dir
from hpp_irrt.scale import GuideOptions, problem_scale
from hpp_irrt.scene_generators import generate
from hpp_irrt.session import InteractiveSession, interaction_options

#: The guide of the copies: hole.toml's, with rotations (so that rotations are checked too).
GUIDE = [([-0.7, 0.5, 0.5], [0.0, 0.0, 0.0]), ([0.0, 0.0, 0.0], [0.3, -0.2, 0.8])]
GUIDE += [([0.7, -0.5, -0.5], [0.0, 0.0, 0.0])]


def hole_copy(tmp_path: Path, factor: float) -> Problem:
    """The hole problem (0.30 hole) with every length × ``factor``: cube, wall, bounds, query,
    guide, resolution, extend step (the rotation weight and margin follow by default)."""
    folder = tmp_path / f"x{factor:g}"
    folder.mkdir(exist_ok=True)
    cube = (robots_dir() / "cube" / "cube.urdf").read_text()
    size = " ".join([f"{0.2 * factor:g}"] * 3)
    (folder / "cube.urdf").write_text(cube.replace('size="0.2 0.2 0.2"', f'size="{size}"'))
    wall = folder / "wall.urdf"
    wall.write_text(
        generate(
            "wall_with_hole",
            hole_size=0.3 * factor,
            wall_thickness=0.1 * factor,
            wall_extent=2.0 * factor,
        )
    )

    def pose(xyz, rpy=(0.0, 0.0, 0.0)):
        return pin.SE3ToXYZQUAT(pin.SE3(pin.rpy.rpyToMatrix(np.array(rpy)), factor * np.array(xyz)))

    return Problem(
        load_robot(folder / "cube.urdf", "freeflyer"),
        load_scene([wall]),
        [-factor] * 3,
        [factor] * 3,
        pose(GUIDE[0][0]),
        pose(GUIDE[-1][0]),
        name=f"hole_x{factor:g}",
        resolution=0.01 * factor,
        extend_step=0.2 * factor,
        guide=np.array([pose(xyz, rpy) for xyz, rpy in GUIDE]),
    )


@pytest.fixture(scope="module")
def pair(tmp_path_factory) -> tuple[Problem, Problem]:
    tmp = tmp_path_factory.mktemp("scale")
    return hole_copy(tmp, 1.0), hole_copy(tmp, 100.0)


def normalised(q: np.ndarray, scale: float) -> np.ndarray:
    """A free-flyer configuration with its translation / scale (the rotation as it is)."""
    return np.concatenate([q[:3] / scale, q[3:]])


def test_the_scale_is_the_geometric_mean_of_the_robot_diameter_and_the_bounds_diagonal(pair):
    hole, _ = pair
    diagonal = np.linalg.norm([2.0, 2.0, 2.0])
    assert hole.radius == pytest.approx(np.sqrt(3) * 0.1)
    assert hole.scale == pytest.approx(np.sqrt(2 * hole.radius * diagonal))
    assert hole.scale == pytest.approx(1.095, abs=1e-3)
    # a metre-sized problem has a scale near 1 m (the relative defaults keep their values)
    for name, expected in (("silencer", 1.61), ("apartment", 2.73)):
        assert load_problem(name).scale == pytest.approx(expected, abs=0.01)
    # a robot with no size counts as a thousandth of the diagonal, not zero
    assert problem_scale(0.0, [0, 0], [3, 4]) == pytest.approx(np.sqrt(5e-3 * 5))


def test_a_copy_x100_has_a_scale_x100(pair):
    hole, copy = pair
    assert copy.scale == pytest.approx(100 * hole.scale, rel=1e-12)


@pytest.mark.parametrize("level", list(DEXTERITIES))
def test_the_simulated_user_timeline_is_the_same_in_normalised_units(pair, level):
    hole, copy = pair
    a = make_device("simulated", hole, level, seed=7)
    b = make_device("simulated", copy, level, seed=7)
    assert b.duration == pytest.approx(a.duration, rel=1e-12)
    np.testing.assert_allclose(b.waypoint_times, a.waypoint_times, rtol=1e-12)
    assert 5.0 < a.duration < 60.0  # a human pace: seconds, not the hours of fixed m/s on cm
    # the same normalised force, received at the same time, acts the same
    force = np.array([0.02, -0.01, 0.03, 0.1, 0.0, -0.2])  # scales, then radians
    times = np.linspace(0.0, a.duration + 1.0, 301)
    for i, t in enumerate(times):
        if i == 100:
            a.send_force(force * np.r_[hole.scale * np.ones(3), np.ones(3)])
            b.send_force(force * np.r_[copy.scale * np.ones(3), np.ones(3)])
        qa, qb = a.read(t).q, b.read(t).q
        np.testing.assert_allclose(
            normalised(qb, copy.scale), normalised(qa, hole.scale), atol=1e-9
        )
    # and the user did move: tremor, straying and the drift are there
    assert a.tremor_rms > 0 and a.stray_rms > 0
    assert hole.space.distance(a.configuration_at(a.duration / 2), a.nominal(a.duration / 2)) > 0


def test_the_haptic_hand_timeline_is_the_same_in_normalised_units(pair):
    hole, copy = pair
    a, b = make_device("haptic", hole, seed=2), make_device("haptic", copy, seed=2)
    assert a.dexterity.name == b.dexterity.name == "medium"
    for t in np.linspace(0.0, 15.0, 40):
        qa, qb = a.read(t).q, b.read(t).q
        np.testing.assert_allclose(
            normalised(qb, copy.scale), normalised(qa, hole.scale), atol=1e-9
        )
    # the same normalised pseudo-force renders the same force (newtons are not scaled)
    fa = np.array([0.01, 0.02, -0.01, 0.0, 0.0, 0.0])
    a.send_force(fa * hole.scale)
    b.send_force(fa * copy.scale)
    np.testing.assert_allclose(b.last_force, a.last_force, rtol=1e-12)
    assert 0.0 < np.linalg.norm(a.last_force) < a.options.force_amplitude  # within ε: a spring


def test_the_planner_and_device_loop_options_follow_the_scale(pair):
    hole, copy = pair
    for level, dexterity in DEXTERITIES.items():
        a = interaction_options(hole, dexterity)
        b = interaction_options(copy, dexterity)
        assert a.sampling.sigma == pytest.approx(dexterity.sigma * hole.scale), level
        assert b.sampling.sigma == pytest.approx(100 * a.sampling.sigma)
        assert b.forces.goal_epsilon == pytest.approx(100 * a.forces.goal_epsilon)
        assert b.sampling.uniform_fraction == a.sampling.uniform_fraction
    la, lb = DeviceLoopOptions().at_scale(hole.scale), DeviceLoopOptions().at_scale(copy.scale)
    for key in ("idle_speed", "max_jump", "bounds_margin"):
        assert getattr(lb, key) == pytest.approx(100 * getattr(la, key)), key
    assert (lb.horizon, lb.idle_timeout, lb.rate) == (la.horizon, la.idle_timeout, la.rate)
    # values given are absolute, kept at any scale
    assert DeviceLoopOptions(max_jump=3.0).at_scale(copy.scale).max_jump == 3.0


def test_a_session_sets_sigma_from_the_users_dexterity(pair):
    hole, copy = pair
    sigmas = {}
    for level in DEXTERITIES:
        session = InteractiveSession(copy, make_device("simulated", copy, level))
        assert session.dexterity.name == level
        sigmas[level] = session.options.sampling.sigma
        assert session.loop_options.max_jump == pytest.approx(0.5 * copy.scale)
    assert sigmas["novice"] > sigmas["medium"] > sigmas["expert"]  # σ grows as dexterity falls
    assert sigmas["medium"] == pytest.approx(0.03 * copy.scale)
    # a device that does not know its user: medium, unless the session is told
    keyboard = make_device("keyboard", copy, widget=_Widget())
    assert InteractiveSession(copy, keyboard).options.sampling.sigma == sigmas["medium"]
    told = InteractiveSession(copy, keyboard, dexterity="novice")
    assert told.options.sampling.sigma == sigmas["novice"]
    # options given are used as they are
    given = interaction_options(hole, DEXTERITIES["expert"])
    assert InteractiveSession(copy, keyboard, options=given).options is given


class _Widget:
    held: list[str] = []
    pad = [0.0, 0.0]
    beat = 0


# -- the [guide] table -------------------------------------------------------------------------


def hole_file(tmp_path: Path, guide_table: str) -> Path:
    """hole.toml with its robot path made absolute and ``guide_table`` appended after [guide]."""
    text = (problems_dir() / "hole.toml").read_text()
    text = text.replace("../../robots/", f"{robots_dir()}/")
    lines, out, in_guide = text.splitlines(), [], False
    for line in lines:
        if line.startswith("["):
            if in_guide:
                out.append(guide_table)
            in_guide = line.split("#")[0].strip() == "[guide]"
        out.append(line)
    if in_guide:
        out.append(guide_table)
    assert "[guide]" in text
    path = tmp_path / "hole_guide.toml"
    path.write_text("\n".join(out) + "\n")
    return path


def test_guide_overrides_are_honoured(tmp_path):
    table = (
        "scale = 2.0\nspeed = 0.5\nsigma = 0.3\npatience = 5.0\n"
        "[guide.novice]\nstray = 0.01\ndwell = 2.0"
    )
    # (the level table comes after the waypoints, so appending it is enough)
    problem = load_problem(hole_file(tmp_path, table))
    assert problem.scale == 2.0
    assert problem.guide is not None and len(problem.guide) == 3
    medium = make_device("simulated", problem, "medium")
    assert medium.speed == pytest.approx(0.5)  # absolute, problem units / s
    assert medium.stray_rms == pytest.approx(DEXTERITIES["medium"].stray * 2.0)  # relative
    novice = make_device("simulated", problem, "novice")
    assert novice.speed == pytest.approx(0.5) and novice.stray_rms == pytest.approx(0.01)
    assert novice.dexterity.dwell == 2.0
    assert novice.dexterity.patience == medium.dexterity.patience == 5.0  # a time: not scaled
    assert InteractiveSession(problem, novice).options.sampling.sigma == pytest.approx(0.3)
    # the scale alone moves every relative default
    keyboard = make_device("keyboard", problem, widget=_Widget())
    assert keyboard.options.speeds[:3] == pytest.approx((0.4, 0.4, 0.4))
    assert keyboard.options.speeds[3:] == (1.0, 1.0, 1.0)


def test_a_guide_table_may_hold_only_settings(tmp_path):
    path = tmp_path / "p.toml"
    text = (problems_dir() / "hole.toml").read_text().replace("../../robots/", f"{robots_dir()}/")
    head = text.split("[guide]")[0]
    path.write_text(head + "[guide]\nscale = 3.0\n")
    problem = load_problem(path)
    assert problem.guide is None and problem.scale == 3.0


@pytest.mark.parametrize(
    "table, match",
    [
        ("scale = 0.0", r"\[guide\] scale must be > 0"),
        ("scale = 'big'", r"\[guide\] scale must be a finite number"),
        ("speed = -1.0", r"\[guide\] speed: mean speed along the guide.*got -1.0"),
        ("speed = 0", r"\[guide\] speed: .*> 0.*got 0"),
        ("sigma = 0.0", r"\[guide\] sigma: .*got 0.0"),
        ("patience = -3.0", r"\[guide\] patience: time the user waits .*got -3.0"),
        ("tremor = true", r"\[guide\] tremor must be a finite number"),
        ("sped = 1.0", r"\[guide\]: unknown key 'sped'; known: waypoints, scale, speed"),
        ("[guide.meduim]\nspeed = 1.0", r"unknown key 'meduim'"),
        ("novice = 3.0", r"\[guide\]\.novice must be a table"),
        ("[guide.expert]\nspeed = -2.0", r"\[guide\]\.expert speed: .*got -2.0"),
        ("[guide.expert]\nfast = 1", r"\[guide\]\.expert: unknown key 'fast'"),
    ],
)
def test_bad_guide_overrides_are_refused_naming_the_file_and_key(tmp_path, table, match):
    path = hole_file(tmp_path, table)
    with pytest.raises(ProblemError, match=match) as info:
        load_problem(path)
    assert str(path) in str(info.value)


def test_guide_options_in_code_are_checked():
    with pytest.raises(ProblemError, match="scale must be > 0"):
        GuideOptions(scale=-1.0)
    options = GuideOptions(scale=2.0, user={"speed": 1.0}, levels={"novice": {"speed": 0.5}})
    assert options.overrides("novice") == {"speed": 0.5}
    assert options.overrides("expert") == {"speed": 1.0}
