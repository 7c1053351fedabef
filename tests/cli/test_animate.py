"""``hpp-irrt animate``: the walking animation of a planar run record, and bad records."""

from __future__ import annotations

import numpy as np
import pytest

from hpp_irrt.locomotion import HumanModel, load_or_build
from hpp_irrt.locomotion.animation import Animation
from hpp_irrt.records import Record
from hpp_irrt.scene_generators import UrdfBuilder

from .conftest import run_cli


def scene_urdf() -> str:
    """A table on the floor, as a scene URDF."""
    builder = UrdfBuilder("box_scene", root_link="world")
    builder.box("table", size=(0.8, 0.6, 0.8), xyz=(1.0, 1.5, 0.4))
    return builder.to_string()


@pytest.fixture(scope="module")
def library(tmp_path_factory):
    """The gait library, built once in a temporary file (not the user's cache)."""
    return load_or_build(human=HumanModel(), cache=tmp_path_factory.mktemp("gait") / "lib.npz")


@pytest.fixture
def use_library(library, monkeypatch):
    monkeypatch.setattr("hpp_irrt.locomotion.gait_library.load_or_build", lambda **kw: library)


def write_record(file, path, root_joint="planar", scenes=()):
    """A run record of ``path`` (no problem behind it: only what ``animate`` reads)."""
    path = np.asarray(path, dtype=float)
    record = Record(
        kind="run",
        problem={"name": "test"},
        planner="rrt",
        seed=0,
        solved=True,
        time=0.1,
        iterations=1,
        nodes=2,
        collision_checks=1,
        collision_seconds=0.0,
        termination="solved",
        nq=path.shape[1],
        root_joint=root_joint,
        scene_urdfs=[str(s) for s in scenes],
        path=path.tolist(),
    )
    return record.write(file)


def short_planar_path() -> np.ndarray:
    u = np.linspace(0.0, 1.0, 10)
    theta = 0.2 * u
    return np.column_stack([1.2 * u, 0.3 * u, np.cos(theta), np.sin(theta)])


def test_animates_a_planar_run_with_its_scene(tmp_path, use_library, capsys):
    scene = tmp_path / "scene.urdf"
    scene.write_text(scene_urdf())
    record = write_record(tmp_path / "run.json", short_planar_path(), scenes=[scene])
    html = tmp_path / "a.html"
    code, printed, _ = run_cli(capsys, "animate", "--path", record, "--html", html)
    assert code == 0 and "footsteps" in printed and f"wrote {html}" in printed
    assert html.stat().st_size > 1_000_000


def test_a_scene_moved_with_the_record_is_found(tmp_path, use_library, capsys, monkeypatch):
    drawn = []
    monkeypatch.setattr(
        Animation, "save_html", lambda self, path, scene_urdfs=(): drawn.extend(scene_urdfs)
    )
    gone = tmp_path / "elsewhere" / "run.wall.urdf"
    (tmp_path / "run.wall.urdf").write_text(scene_urdf())  # next to the record
    record = write_record(tmp_path / "run.json", short_planar_path(), scenes=[gone])
    code, _, _ = run_cli(capsys, "animate", "--path", record, "--html", tmp_path / "b.html")
    assert code == 0 and drawn == [tmp_path / "run.wall.urdf"]


def test_translation2d_walks_forwards(tmp_path, use_library, capsys, monkeypatch):
    animations = []
    monkeypatch.setattr(
        Animation, "save_html", lambda self, path, scene_urdfs=(): animations.append(self)
    )
    u = np.linspace(0, 1, 8)
    record = write_record(tmp_path / "run.json", np.column_stack([u, u]), "translation2d")
    code, _, _ = run_cli(
        capsys, "animate", "--path", record, "--html", tmp_path / "d.html", "--no-scene"
    )
    assert code == 0
    (anim,) = animations
    moving = anim.times < anim.motion_duration
    heading = anim.root[moving, 2]
    np.testing.assert_allclose(
        heading[len(heading) // 4 : -len(heading) // 4], np.pi / 4, atol=0.05
    )


def test_a_free_flyer_run_is_refused(tmp_path, capsys):
    record = write_record(tmp_path / "run.json", [[0, 0, 0, 0, 0, 0, 1], [1, 0, 0, 0, 0, 0, 1]],
                          "freeflyer")  # fmt: skip
    code, _, err = run_cli(capsys, "animate", "--path", record, "--html", tmp_path / "b.html")
    assert code == 2 and "'freeflyer'" in err and "planar" in err
    assert not (tmp_path / "b.html").exists()


@pytest.mark.parametrize(
    ("content", "match"),
    [("{not json", "truncated or corrupt record"), ('{"nq": 4}', "not an hpp-irrt record")],
)
def test_bad_records_are_refused(tmp_path, capsys, content, match):
    file = tmp_path / "bad.json"
    file.write_text(content)
    code, _, err = run_cli(capsys, "animate", "--path", file, "--html", tmp_path / "c.html")
    assert code == 2 and match in err


def test_an_unsolved_run_is_refused(tmp_path, capsys):
    record = write_record(tmp_path / "run.json", np.zeros((0, 4)))
    code, _, err = run_cli(capsys, "animate", "--path", record, "--html", tmp_path / "c.html")
    assert code == 2 and "empty path (was the problem solved?)" in err


def test_a_bezier_walk_is_rebuilt_from_its_record(tmp_path, use_library, capsys):
    """A Bézier root path is animated along its curves (rebuilt from the recorded control
    points), not along straight lines between its waypoints."""
    from hpp_irrt import RRT, load_problem
    from hpp_irrt.records import run_record

    problem = load_problem("apartment", steering="bezier", distance="forward")
    planner = RRT(problem, seed=1)
    solution = planner.solve(time_limit=120)
    assert solution.solved
    record = run_record(problem, planner, solution, solution.path, 0.0)
    file = record.write(tmp_path / "walk.json")
    again = Record.read(file)
    assert again.path_params and again.local_path["kind"] == "bezier"
    rebuilt = again.path_object(again.load_problem())
    s = np.linspace(0, solution.path.length, 200)
    np.testing.assert_allclose(rebuilt.eval_many(s), solution.path.eval_many(s), atol=1e-9)
    code, printed, _ = run_cli(capsys, "animate", "--path", file, "--html", tmp_path / "w.html")
    assert code == 0 and "footsteps" in printed
