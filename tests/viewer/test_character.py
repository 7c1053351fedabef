"""The character viewer on its own (no locomotion stack): a synthetic walk of the ``human``
model, its page read back — legend, colours, compact meshes and keyframes, autoplay."""

from __future__ import annotations

import ast
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import hpp_irrt.viewer
from hpp_irrt.errors import ModelError
from hpp_irrt.resources import example_robot_data_dir
from hpp_irrt.viewer.character import CharacterViewer, CharacterViewerOptions
from hpp_irrt.viewer.colors import ROBOT_RGBA, css, hex_int
from hpp_irrt.viewer.page import AUTOPLAY_ID

FPS = 30.0
SCENE = """<robot name="box_scene">
  <link name="world"/>
  <link name="table">
    <visual><origin xyz="1.0 1.5 0.4"/><geometry><box size="0.8 0.6 0.8"/></geometry>
    <material name="wood"><color rgba="0.5 0.3 0.1 1"/></material></visual>
  </link>
  <joint name="fix" type="fixed"><parent link="world"/><child link="table"/></joint>
</robot>
"""


@dataclass
class Character:
    model: pin.Model
    urdf_path: Path


@dataclass(frozen=True)
class Step:
    foot: int
    x: float
    y: float
    yaw: float


@dataclass
class Walk:
    configurations: np.ndarray
    fps: float
    root: np.ndarray
    root_path: np.ndarray | None
    footsteps: list[Step]


def human_urdf() -> Path:
    return example_robot_data_dir() / "human_description" / "robots" / "human.urdf"


@pytest.fixture(scope="module")
def character() -> Character:
    urdf = human_urdf()
    return Character(pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer()), urdf)


def synthetic_walk(model: pin.Model, seconds: float = 2.0) -> Walk:
    """1 m/s along x, legs and arms swinging at 1 Hz, standing still for the last 0.5 s."""
    upright = pin.Quaternion(pin.rpy.rpyToMatrix(np.pi / 2, 0.0, 0.0)).coeffs()  # Y up -> Z up
    swings = {"left_hip_Z": 0.0, "right_hip_Z": np.pi, "left_shoulder_Z": np.pi}
    frames = int(seconds * FPS) + 1
    Q, root = [], []
    for k in range(frames):
        t = min(k / FPS, seconds - 0.5)
        q = pin.neutral(model)
        q[:3], q[3:7] = [t, 0.0, 0.95], upright
        for name, phase in swings.items():
            q[model.joints[model.getJointId(name)].idx_q] = 0.4 * np.sin(2 * np.pi * t + phase)
        Q.append(q)
        root.append([t, 0.0, 0.0])
    steps = [Step(k % 2, 0.3 * k, 0.1 * (1 - 2 * (k % 2)), 0.0) for k in range(5)]
    return Walk(np.array(Q), FPS, np.array(root), None, steps)


@pytest.fixture(scope="module")
def shown(character, tmp_path_factory):
    """A viewer with a scene and the synthetic walk; its page (autoplay on, then off)."""
    scene = tmp_path_factory.mktemp("scene") / "table.urdf"
    scene.write_text(SCENE)
    walk = synthetic_walk(character.model)
    with CharacterViewer(human=character) as viewer:
        viewer.show_scene(scene)
        sent = viewer.load_animation(walk)
        out = tmp_path_factory.mktemp("html")
        pages = (viewer.save_html(out / "on.html"), viewer.save_html(out / "off.html", False))
        yield viewer, walk, sent, pages[0].read_text(), pages[1].read_text()


def test_the_viewer_imports_nothing_of_the_locomotion_stack():
    package = Path(hpp_irrt.viewer.__file__).parent
    for module in package.glob("*.py"):
        for node in ast.walk(ast.parse(module.read_text())):
            if isinstance(node, ast.ImportFrom):
                assert "locomotion" not in (node.module or ""), f"{module.name} imports it"
            if isinstance(node, ast.Import):
                assert not any("locomotion" in a.name for a in node.names), module.name
    code = (
        "import sys, hpp_irrt.viewer.character, hpp_irrt.viewer;"
        "print([m for m in sys.modules if m.startswith('hpp_irrt.locomotion')])"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_the_legend_lists_what_was_drawn(shown):
    viewer, walk, _, page, _ = shown
    entries = viewer.legend.entries()
    assert list(entries) == [
        "human",
        "scene/table_1",
        "root_path",
        "footprints/left",
        "footprints/right",
    ]
    assert entries["human"].colors == (css(ROBOT_RGBA),)
    assert "walking, 2.0 s" in entries["human"].detail
    assert entries["scene/table_1"].label == "obstacles: table"
    assert entries["footprints/left"].detail == "(3)"  # steps 0, 2, 4
    assert entries["footprints/right"].detail == "(2)"
    for key in entries:
        assert f'data-key="{key}"' in page


def test_no_footprints_no_path_no_scene_means_no_such_entries(character):
    options = CharacterViewerOptions(footprints=False, root_path=False)
    with CharacterViewer(human=character, options=options) as viewer:
        viewer.load_animation(synthetic_walk(character.model, seconds=1.0))
        assert list(viewer.legend.entries()) == ["human"]
        assert "/footprints" not in viewer.static_html()


def test_the_character_has_the_robot_colour_and_the_scene_is_translucent(shown, page_commands):
    commands = [c for c in page_commands(shown[3]) if c["type"] == "set_object"]
    body = [c for c in commands if "/human/visuals/" in c["path"]]
    scene = [c for c in commands if "/scene/" in c["path"]]
    assert len(body) == 23 and len(scene) == 1
    assert {c["object"]["materials"][0]["color"] for c in body} == {hex_int(ROBOT_RGBA)}
    (material,) = scene[0]["object"]["materials"]
    assert material["transparent"] and material["opacity"] < 1.0
    assert material["color"] != hex_int(ROBOT_RGBA)


def test_meshes_are_indexed_buffers_far_smaller_than_the_mesh_files(shown, page_commands):
    viewer, commands = shown[0], page_commands(shown[3])
    sent = stl = 0
    for obj in viewer.visual_model.geometryObjects:
        path = viewer.vis[viewer.viz.node(obj)].path.lower()
        (command,) = [c for c in commands if c["path"] == path and c["type"] == "set_object"]
        (geometry,) = command["object"]["geometries"]
        assert geometry["type"] == "BufferGeometry"
        assert geometry["data"]["index"]["type"] == "Uint16Array"
        positions = geometry["data"]["attributes"]["position"]["array"].reshape(-1, 3)
        index = geometry["data"]["index"]["array"].reshape(-1, 3)
        assert len(positions) == obj.geometry.num_vertices and len(index) == obj.geometry.num_tris
        sent += command["page_bytes"]
        stl += 4 / 3 * Path(obj.meshPath).stat().st_size  # what embedding the file costs
    assert sent < 0.35 * stl


def test_footprints_are_one_mesh_per_foot(shown, page_commands):
    feet = [c for c in page_commands(shown[3]) if "/footprints/" in c["path"]]
    assert sorted(c["path"].rsplit("/", 1)[-1] for c in feet) == ["left", "right"]
    for command, steps in zip(sorted(feet, key=lambda c: c["path"]), (3, 2), strict=True):
        (geometry,) = command["object"]["geometries"]
        assert geometry["data"]["attributes"]["position"]["array"].size == 3 * 4 * steps


def test_the_replay_is_within_the_tolerance_of_every_frame_with_fewer_keys(
    shown, page_commands, page_animation, replay_distance
):
    viewer, walk, sent, page, _ = shown
    animation = page_animation(page_commands(page))
    model, data = viewer.human.model, viewer.human.model.createData()
    gdata = viewer.visual_model.createData()
    placements = []
    for q in walk.configurations:
        pin.forwardKinematics(model, data, q)
        pin.updateGeometryPlacements(model, data, viewer.visual_model, gdata)
        placements.append([m.copy() for m in gdata.oMg])
    worst = 0.0
    for j, obj in enumerate(viewer.visual_model.geometryObjects):
        tracks = animation[viewer.vis[viewer.viz.node(obj)].path.lower()]
        vertices = np.asarray(obj.geometry.vertices())  # scale applied, node frame
        for k in range(len(placements)):
            worst = max(
                worst, replay_distance(tracks, k, placements[k][j], placements[0][j], vertices)
            )
    assert worst <= viewer.options.keyframe_tolerance * (1 + 1e-3) + 1e-6
    assert sent.keys < 0.6 * sent.original_keys


def test_autoplay_on_by_default_off_on_request(shown, page_commands):
    _, _, _, on, off = shown
    assert AUTOPLAY_ID in on and AUTOPLAY_ID not in off
    for page in (on, off):
        (command,) = [c for c in page_commands(page) if c["type"] == "set_animation"]
        assert command["options"]["play"] is False  # the live viewer does not autoplay


def test_the_camera_frames_the_walk(shown):
    viewer, walk = shown[0], shown[1]
    x = walk.root[:, 0]
    np.testing.assert_allclose(
        viewer._camera.target, [0.5 * (x.min() + x.max()), 0.0, 0.9], atol=1e-9
    )


def test_a_character_without_meshes_or_without_model_is_refused(tmp_path):
    urdf = tmp_path / "ghost.urdf"
    urdf.write_text(
        '<robot name="ghost"><link name="body"><visual><geometry>'
        '<mesh filename="missing.stl"/></geometry></visual></link></robot>'
    )
    ghost = Character(pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer()), urdf)
    import meshcat

    vis = meshcat.Visualizer(zmq_url=None)
    try:
        with pytest.raises(ModelError, match="ghost.urdf"):
            CharacterViewer(vis, human=ghost)
        with pytest.raises(TypeError, match="needs the character"):
            CharacterViewer(vis)
    finally:
        vis.window.server_proc.kill()
        vis.window.server_proc.wait(timeout=10)
