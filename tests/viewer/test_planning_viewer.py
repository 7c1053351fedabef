from __future__ import annotations

import json
import re

import numpy as np
import pytest

from hpp_irrt import RRT, Problem, RRTConnect, load_robot, load_scene
from hpp_irrt.resources import robots_dir
from hpp_irrt.scene_generators import generate
from hpp_irrt.steering.path import Path
from hpp_irrt.viewer import PlanningViewer, close_server, shared_visualizer
from hpp_irrt.viewer.colors import ROBOT_RGBA, SCENE_OPACITY, hex_int
from hpp_irrt.viewer.legend import LEGEND_ID
from hpp_irrt.viewer.page import AUTOPLAY_ID, CAMERA_ID
from hpp_irrt.viewer.planning_viewer import TREE_LABELS


@pytest.fixture
def viewer(hole):
    view = PlanningViewer(hole)
    yield view
    close_server()


def grown_tree(problem: Problem, steps: int = 6):
    """A small RRT tree (RRT labels its nodes with their distance to the goal)."""
    planner = RRT(problem, seed=0)
    planner.start_solve()
    for _ in range(steps):
        planner.step()
    return planner.trees[0]


def rgb(css: str) -> np.ndarray:
    return np.array([int(css[i : i + 2], 16) for i in (1, 3, 5)]) / 255.0


def test_tree_chunks_are_appended_not_resent(hole):
    planner = RRTConnect(hole, seed=0)
    planner.start_solve()
    viewer = PlanningViewer(hole)
    try:
        tree = planner.trees[0]
        sent = []
        for _ in range(4):
            planner.step()
            sent.append(viewer.update_tree(tree))
        assert sum(sent) == len(tree) - 1
        assert viewer.update_tree(tree) == 0  # nothing new, nothing sent
        assert len(viewer._tree_chunks["tree"]) == sum(1 for n in sent if n)
        viewer.show_tree(tree, color_by="collisions")
        viewer.show_arrow("fa", np.zeros(3), np.array([0.2, 0.0, 0.1]), 0xFF0000)
        viewer.show_user_path(
            np.array([hole.q_start, hole.q_goal, hole.q_start]), np.array([False, True, False])
        )
        html = viewer.static_html()
        assert "<html" in html.lower() and len(html) > 50_000
    finally:
        close_server()


def test_one_server_per_process_killed_on_close():
    a = shared_visualizer()
    b = shared_visualizer()
    assert a is b
    proc = a.window.server_proc
    assert proc.poll() is None
    close_server()
    assert proc.poll() is not None


# -- legend ---------------------------------------------------------------------------------
def test_the_legend_lists_what_is_drawn_and_nothing_else(viewer, hole):
    assert set(viewer.legend.entries()) == {"robot", "scene", "markers/start", "markers/goal"}
    viewer.update_tree(grown_tree(hole))
    assert "trees/tree" in viewer.legend.entries()
    Q = np.array([hole.q_start, hole.q_goal])
    viewer.show_user_path(Q, np.array([False, False]))
    entries = viewer.legend.entries()
    assert "paths/user/free" in entries and "paths/user/colliding" not in entries
    viewer.show_user_path(np.array([hole.q_start, hole.q_goal, hole.q_start]), [0, 1, 0])
    entries = viewer.legend.entries()
    assert "paths/user/colliding" in entries
    assert entries["paths/user/colliding"].detail == "100 % of it"  # both segments touch it
    assert "paths/user/free" not in entries
    Q = np.array([hole.q_start] * 400 + [hole.q_goal])
    viewer.show_user_path(Q, np.r_[np.zeros(399, bool), True, False])  # 2 of 400 segments
    entries = viewer.legend.entries()
    assert entries["paths/user/colliding"].detail == "0.5 % of it"
    assert "paths/user/free" in entries
    viewer.show_arrow("Fa", np.zeros(3), np.array([0.1, 0.0, 0.0]), 0xDD2222)
    assert viewer.legend.entries()["arrows/Fa"].colors == ("#dd2222",)
    assert "planner" in viewer.legend.entries()["arrows/Fa"].label
    viewer.show_arrow("Fa", np.zeros(3), np.zeros(3), 0xDD2222)  # hidden: out of the legend
    assert "arrows/Fa" not in viewer.legend.entries()
    # the page shows exactly these entries, in this order
    html = viewer.static_html()
    keys = re.findall(r'<li data-key="([^"]+)"', html)
    assert keys == list(viewer.legend.entries())
    assert html.index(f'id="{LEGEND_ID}"') < html.index("</body>")


@pytest.mark.parametrize("label", ["goal_distance", "iteration", "collisions"])
def test_the_tree_legend_gives_the_label_its_range_and_the_colours_drawn(
    viewer, hole, label, page_commands
):
    tree = grown_tree(hole)
    viewer.show_tree(tree, color_by=label)
    entry = viewer.legend.entries()["trees/tree"]
    assert TREE_LABELS[label] in entry.label and entry.kind == "gradient"
    values = getattr(tree, label)[: len(tree)].astype(float)
    low, high = re.match(r"([-\d.e+]+) → ([-\d.e+]+)", entry.detail).groups()
    np.testing.assert_allclose([float(low), float(high)], [values.min(), values.max()], rtol=5e-3)
    assert ("log scale" in entry.detail) == (label == "collisions")
    # the edges drawn into the lowest and highest nodes have the legend's end colours
    (command,) = [
        c for c in page_commands(viewer.static_html()) if c["path"].endswith("/tree/chunk0")
    ]
    (geometry,) = command["object"]["geometries"]
    colours = geometry["data"]["attributes"]["color"]["array"].reshape(-1, 3)[1::2]  # children
    _, child = tree.edges()
    if values.max() > values.min():
        np.testing.assert_allclose(
            colours[np.argmin(values[child])], rgb(entry.colors[0]), atol=0.01
        )
        np.testing.assert_allclose(
            colours[np.argmax(values[child])], rgb(entry.colors[-1]), atol=0.01
        )


def test_an_unknown_tree_label_is_refused(viewer, hole):
    with pytest.raises(ValueError, match="'age'"):
        viewer.show_tree(grown_tree(hole), color_by="age")


# -- robot, scene, camera -------------------------------------------------------------------
def test_the_robot_has_its_own_colour_and_the_scene_is_translucent(viewer, hole, page_commands):
    objects = [c for c in page_commands(viewer.static_html()) if c["type"] == "set_object"]
    visuals = [c for c in objects if "/world/visuals/" in c["path"]]
    robot_names = {o.name for o in hole.robot.visual_model.geometryObjects}
    robot = [c for c in visuals if c["path"].rsplit("/", 1)[-1] in robot_names]
    scene = [c for c in visuals if c not in robot]
    assert robot and scene
    for c in robot:
        (material,) = c["object"]["materials"]
        assert material["color"] == hex_int(ROBOT_RGBA)
    for c in scene:
        (material,) = c["object"]["materials"]
        assert material["color"] != hex_int(ROBOT_RGBA)
        assert material["transparent"] and material["opacity"] <= SCENE_OPACITY


def test_robot_color_none_keeps_the_urdf_colours_and_the_legend_says_so(hole, page_commands):
    urdf_rgba = hole.robot.visual_model.geometryObjects[0].meshColor
    try:
        viewer = PlanningViewer(hole, robot_color=None)
        commands = page_commands(viewer.static_html())
    finally:
        close_server()
    name = hole.robot.visual_model.geometryObjects[0].name
    (command,) = [
        c for c in commands if c["type"] == "set_object" and c["path"].endswith("/visuals/" + name)
    ]
    assert command["object"]["materials"][0]["color"] == hex_int(urdf_rgba)
    assert viewer.legend.entries()["robot"].colors == (f"#{hex_int(urdf_rgba):06x}",)


def test_the_camera_frames_the_bounds_even_away_from_the_origin(tmp_path, page_commands):
    wall = tmp_path / "wall.urdf"
    wall.write_text(generate("wall_with_hole", hole_size=0.34))
    robot = load_robot(robots_dir() / "cube" / "cube.urdf", "freeflyer")
    problem = Problem(
        robot,
        load_scene([wall]),
        [-1, -1, -1],
        [1, 1, 5],  # centre (0, 0, 2): the world origin is near the bottom of the bounds
        [-0.7, 0.5, 0.5, 0, 0, 0, 1],
        [0.7, -0.5, -0.5, 0, 0, 0, 1],
        name="tall",
    )
    try:
        viewer = PlanningViewer(problem)
        np.testing.assert_allclose(viewer.camera.target, [0.0, 0.0, 2.0], atol=1e-9)
        html = viewer.static_html()
    finally:
        close_server()
    script = re.search(f'<script id="{CAMERA_ID}">(.*?)</script>', html).group(1)
    target = json.loads(re.search(r"var t=(\[[^\]]*\])", script).group(1))
    np.testing.assert_allclose(target, [0.0, 2.0, 0.0], atol=1e-9)  # three.js: Y up
    half_diagonal = 0.5 * np.linalg.norm([2.0, 2.0, 6.0])
    assert viewer.camera.distance * np.sin(np.radians(37.5)) >= half_diagonal  # all in view


# -- replay ---------------------------------------------------------------------------------
def _path(problem: Problem) -> Path:
    mid = np.array([0.0, 0.0, 0.0, *np.array([0.3826834, 0.0, 0.0, 0.9238795])])  # 45° about x
    return Path(problem.space, np.array([problem.q_start, mid, problem.q_goal]))


def test_autoplay_is_on_by_default_and_can_be_turned_off(viewer, hole, tmp_path, page_commands):
    viewer.animate(_path(hole))
    assert AUTOPLAY_ID in viewer.static_html()
    assert AUTOPLAY_ID in viewer.save_html(tmp_path / "a.html").read_text()
    off = viewer.save_html(tmp_path / "b.html", autoplay=False).read_text()
    assert AUTOPLAY_ID not in off
    # the live viewer does not autoplay: the command itself says play: false
    (command,) = [c for c in page_commands(off) if c["type"] == "set_animation"]
    assert command["options"]["play"] is False


def test_the_replay_follows_the_path_within_the_tolerance_with_few_keys(
    viewer, hole, page_commands, page_animation, replay_distance
):
    import pinocchio as pin

    path = _path(hole)
    sent = viewer.animate(path, fps=30)
    animation = page_animation(page_commands(viewer.static_html()))
    pv = viewer.pin_viewer
    frames = sent.frames
    Q = path.eval_many(np.linspace(0.0, path.length, frames))
    tolerance = viewer.keyframe_tolerance * hole.radius
    worst = 0.0
    for name in viewer.robot_visual_names:
        gid = pv.visual_model.getGeometryId(name)
        obj = pv.visual_model.geometryObjects[gid]
        tracks = animation[pv.viewer[pv.node(obj)].path.lower()]
        obj.geometry.computeLocalAABB()
        box = obj.geometry.aabb_local
        lo, hi = np.asarray(box.min_), np.asarray(box.max_)
        corners = np.array(np.meshgrid(*zip(lo, hi, strict=True))).T.reshape(-1, 3)
        placements = []
        for q in Q:
            pin.forwardKinematics(pv.model, pv.data, q)
            pin.updateGeometryPlacements(pv.model, pv.data, pv.visual_model, pv.visual_data)
            placements.append(pv.visual_data.oMg[gid].copy())
        for k, placement in enumerate(placements):
            worst = max(worst, replay_distance(tracks, k, placement, placements[0], corners))
    assert worst <= tolerance * (1 + 1e-3) + 1e-6
    # two geodesic segments at constant speed: a handful of keys instead of every frame
    assert sent.keys <= 0.1 * sent.original_keys


def test_redrawing_an_arrow_does_not_pile_up_properties_in_the_page(viewer, page_commands):
    for k in range(50):  # a live session redraws the forces ~10 times a second
        viewer.show_arrow("Fu", np.zeros(3), np.array([0.1, 0.01 * k, 0.0]), 0x22AA22)
    viewer.show_arrow("Fu", np.zeros(3), np.zeros(3), 0x22AA22)
    viewer.show_arrow("Fu", np.zeros(3), np.zeros(3), 0x22AA22)
    props = [
        c
        for c in page_commands(viewer.static_html())
        if c["type"] == "set_property" and c["path"].endswith("/arrows/Fu")
    ]
    assert [c["value"] for c in props] == [True, False]
