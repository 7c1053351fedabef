"""The meshcat character viewer (HTML replay); the ``hpp-irrt animate`` subcommand is tested
in ``tests/cli/test_animate.py``."""

from __future__ import annotations

import numpy as np
import pytest

from hpp_irrt.locomotion import animate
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
