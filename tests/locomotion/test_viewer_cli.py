"""The meshcat character viewer (HTML replay) and the ``hpp-irrt animate`` subcommand."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pytest

from hpp_irrt.locomotion import animate
from hpp_irrt.locomotion.cli import add_animate_parser, run_animate
from hpp_irrt.viewer.character import CharacterViewer

SCENE = """<robot name="box_scene">
  <link name="world"/>
  <link name="table">
    <visual><origin xyz="1.0 1.5 0.4"/><geometry><box size="0.8 0.6 0.8"/></geometry></visual>
    <collision><origin xyz="1.0 1.5 0.4"/><geometry><box size="0.8 0.6 0.8"/></geometry></collision>
  </link>
  <joint name="fix" type="fixed"><parent link="world"/><child link="table"/></joint>
</robot>
"""


def short_path() -> np.ndarray:
    u = np.linspace(0.0, 1.0, 10)
    return np.column_stack([1.2 * u, 0.3 * u, 0.2 * u])


@pytest.fixture(scope="module")
def short_walk(controller):
    return animate(short_path(), controller=controller)


def test_html_replay_with_animation(short_walk, human, tmp_path):
    scene = tmp_path / "scene.urdf"
    scene.write_text(SCENE)
    with CharacterViewer(human=human) as viewer:
        proc = viewer.vis.window.server_proc
        viewer.show_scene(scene)
        viewer.load_animation(short_walk)
        out = viewer.save_html(tmp_path / "walk.html")
    assert proc.poll() is not None  # the private meshcat server was shut down
    html = out.read_text()
    assert "MeshCat.Viewer" in html and "viewer.controls.target.set" in html
    assert len(html) > 1_000_000  # meshes, scene, footprints and the animation are embedded


def test_viewer_on_a_given_visualizer(short_walk, human):
    """With a visualizer given, the viewer draws on it and leaves its server alone."""
    import meshcat

    vis = meshcat.Visualizer(zmq_url=None)
    try:
        with CharacterViewer(vis, human=human) as viewer:
            viewer.load_animation(short_walk)
        assert vis.window.server_proc.poll() is None
    finally:
        proc = vis.window.server_proc
        proc.kill()
        proc.wait(timeout=10)


def _parse(argv):
    parser = argparse.ArgumentParser(prog="hpp-irrt")
    add_animate_parser(parser.add_subparsers())
    return parser.parse_args(argv)


def _record(tmp_path, path, root_joint="planar", scenes=()):
    file = tmp_path / "run.json"
    file.write_text(
        json.dumps(
            {
                "problem": "test",
                "nq": len(path[0]),
                "root_joint": root_joint,
                "robot_urdf": "",
                "scene_urdfs": [str(s) for s in scenes],
                "path": [list(map(float, q)) for q in path],
            }
        )
    )
    return file


def test_cli_animates_a_planar_run(tmp_path, library, monkeypatch, capsys):
    monkeypatch.setattr("hpp_irrt.locomotion.cli.load_or_build", lambda **kw: library)
    scene = tmp_path / "scene.urdf"
    scene.write_text(SCENE)
    xyt = short_path()
    planar = np.column_stack([xyt[:, :2], np.cos(xyt[:, 2]), np.sin(xyt[:, 2])])
    args = _parse(
        [
            "animate",
            "--path",
            str(_record(tmp_path, planar, scenes=[scene])),
            "--html",
            str(tmp_path / "a.html"),
        ]
    )
    assert args.func is run_animate
    assert run_animate(args) == 0
    assert (tmp_path / "a.html").stat().st_size > 1_000_000
    assert "footsteps" in capsys.readouterr().out


def test_cli_rejects_a_free_flyer_run(tmp_path, capsys):
    path = [[0, 0, 0, 0, 0, 0, 1], [1, 0, 0, 0, 0, 0, 1]]
    args = _parse(
        [
            "animate",
            "--path",
            str(_record(tmp_path, path, "freeflyer")),
            "--html",
            str(tmp_path / "b.html"),
        ]
    )
    assert run_animate(args) == 2
    assert "'freeflyer'" in capsys.readouterr().err
    assert not (tmp_path / "b.html").exists()


@pytest.mark.parametrize(
    ("content", "match"),
    [("{not json", "not valid JSON"), ('{"nq": 4}', "no 'path'"), ('{"path": []}', "empty path")],
)
def test_cli_rejects_bad_records(tmp_path, capsys, content, match):
    file = tmp_path / "bad.json"
    file.write_text(content)
    assert (
        run_animate(_parse(["animate", "--path", str(file), "--html", str(tmp_path / "c.html")]))
        == 2
    )
    assert match in capsys.readouterr().err


def test_cli_translation2d_heading(tmp_path, library, monkeypatch):
    monkeypatch.setattr("hpp_irrt.locomotion.cli.load_or_build", lambda **kw: library)
    u = np.linspace(0, 1, 8)
    path = np.column_stack([1.0 * u, 1.0 * u])
    args = _parse(
        [
            "animate",
            "--path",
            str(_record(tmp_path, path, "translation2d")),
            "--html",
            str(tmp_path / "d.html"),
            "--no-scene",
        ]
    )
    assert run_animate(args) == 0
