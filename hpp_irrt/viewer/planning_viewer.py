"""meshcat view of a planning problem: scene, robot, tree, paths, pseudo-forces, replay.

Everything is drawn at the *root position* of configurations (the robot origin: x y z for
a free flyer, x y on the floor for planar robots). The tree is sent incrementally — each
:meth:`PlanningViewer.update_tree` call appends the edges added since the previous call as
a new ``LineSegments`` chunk, never resending old ones — and can be redrawn whole, coloured
by a label, with :meth:`PlanningViewer.show_tree`. :meth:`PlanningViewer.animate` keys the
robot's visual geometries along a path into a meshcat animation (decimated keyframes,
:mod:`.keyframes`), and :meth:`PlanningViewer.save_html` writes a standalone replay.

The robot is drawn in the robot colour of :mod:`.colors`, the obstacles lighter and
translucent, and every drawing call records what it drew in :attr:`PlanningViewer.legend`,
which the replay shows over the scene (:mod:`.page`) with a camera framing the problem's
bounds and the robot, and the animation playing on load unless ``autoplay=False``.
"""

from __future__ import annotations

import logging
from pathlib import Path as FilePath

import meshcat
import meshcat.geometry as mg
import meshcat.transformations as mt
import numpy as np

from ..model import build_visual_model
from ..planners.tree import Tree
from ..problem import Problem
from ..steering.path import Path
from .colors import ROBOT_RGBA, colormap, colormap_css, css, scene_rgba
from .keyframes import CompactAnimation
from .legend import Legend, LegendEntry
from .model_visualizer import ModelVisualizer, main_color, set_colors
from .page import CORNER_VIEW, TOP_VIEW, Camera, frame_box, standalone_page
from .server import shared_visualizer

log = logging.getLogger(__name__)

GREEN, RED, BLUE, ORANGE, GREY = 0x22AA22, 0xDD2222, 0x2255DD, 0xFF8800, 0x777777
_FREE_RGB, _COLLIDING_RGB = (0.13, 0.67, 0.13), (0.87, 0.13, 0.13)

#: What the tree colours mean, by ``color_by`` label of :meth:`PlanningViewer.show_tree`.
TREE_LABELS = {
    "collisions": "collisions met extending each node",
    "goal_distance": "distance of each node to the goal",
    "iteration": "iteration that added each node",
}

#: Legend text of the pseudo-force arrows, by arrow name.
ARROW_LABELS = {
    "Fa": "Fa: the planner's pseudo-force (towards its promising nodes)",
    "Fu": "Fu: the user's pseudo-force (the user's motion)",
    "Fr": "Fr: the sampling direction (mix of Fa and Fu)",
}


def _segments(
    starts: np.ndarray, ends: np.ndarray, colors: np.ndarray | None, color: int, width: float = 2.0
):
    points = np.empty((3, 2 * len(starts)), dtype=np.float32)
    points[:, 0::2], points[:, 1::2] = starts.T, ends.T
    if colors is None:
        return mg.LineSegments(
            mg.PointsGeometry(points), mg.LineBasicMaterial(color=color, linewidth=width)
        )
    rgb = np.repeat(np.asarray(colors, dtype=np.float32), 2, axis=0).T
    return mg.LineSegments(
        mg.PointsGeometry(points, color=rgb),
        mg.LineBasicMaterial(vertexColors=True, linewidth=width),
    )


def _percent(fraction: float) -> str:
    pct = 100.0 * float(fraction)
    return "< 0.1 %" if 0 < pct < 0.1 else f"{pct:.0f} %" if pct >= 10 else f"{pct:.1f} %"


def _number(x: float) -> str:
    x = float(x)
    return str(int(x)) if x.is_integer() and abs(x) < 1e9 else f"{x:.3g}"


class PlanningViewer:
    """Draws a :class:`~hpp_irrt.problem.Problem` and what planners make of it in meshcat.

    Args:
        problem: the problem to show.
        visualizer: a meshcat visualizer; default: the process's shared one
            (:func:`~hpp_irrt.viewer.server.shared_visualizer`).
        prefix: meshcat path under which everything is drawn (cleared first).
        floor_height: z of root positions of planar robots (m).
        keyframe_tolerance: largest displacement of a robot vertex in the replay's
            animation from the path, as a fraction of the robot's radius (keyframes within
            it are dropped, :mod:`.keyframes`).
        translucent_scene: draw the obstacles lighter and translucent so that the robot is
            seen through them.
        robot_color: RGBA of the robot (default: :data:`~.colors.ROBOT_RGBA`, a colour
            found nowhere else in the view); None keeps the URDF's colours.
    """

    def __init__(
        self,
        problem: Problem,
        visualizer: meshcat.Visualizer | None = None,
        prefix: str = "hpp_irrt",
        floor_height: float = 0.02,
        keyframe_tolerance: float = 0.002,
        translucent_scene: bool = True,
        robot_color: tuple[float, float, float, float] | None = ROBOT_RGBA,
    ) -> None:
        self.problem = problem
        self.vis = visualizer if visualizer is not None else shared_visualizer()
        self.prefix = prefix
        self.floor_height = floor_height
        self.keyframe_tolerance = keyframe_tolerance
        self.legend = Legend(f"hpp-irrt · {problem.name}")
        self.animation: CompactAnimation | None = None
        self.vis[prefix].delete()
        robot = problem.robot
        visual = build_visual_model(robot, problem.scene)
        n_robot = len(robot.visual_model.geometryObjects)
        if robot_color is not None:
            set_colors(visual, lambda _: robot_color, range(n_robot), override_materials=True)
        self._robot_swatch = (
            css(robot_color)
            if robot_color is not None
            else main_color(list(visual.geometryObjects)[:n_robot])
        )
        if translucent_scene:
            set_colors(visual, scene_rgba, range(n_robot, len(visual.geometryObjects)))
        self.robot_visual_names = [o.name for o in robot.visual_model.geometryObjects]
        self.pin_viewer = ModelVisualizer(robot.model, robot.collision_model, visual)
        self.pin_viewer.initViewer(viewer=self.vis)
        self.pin_viewer.loadViewerModel(rootNodeName=f"{prefix}/world")
        self._tree_chunks: dict[str, list[int]] = {}
        self._arrow_visible: dict[str, bool] = {}
        self._robot_legend()
        scene = list(visual.geometryObjects)[n_robot:]
        if scene:
            names = ", ".join(u.stem for u in problem.scene.urdfs) or "scene"
            self.legend.set(
                "scene",
                LegendEntry(
                    f"obstacles: {names}",
                    (main_color(scene),),
                    detail="(translucent)" if translucent_scene else "",
                ),
            )
        self.show(problem.q_start)
        self._markers()
        self.camera = self._framing_camera()
        self.camera.apply(self.vis)

    # -- geometry helpers ------------------------------------------------------------------
    def positions(self, Q: np.ndarray) -> np.ndarray:
        """Root positions (N, 3) of configurations (see the module docstring)."""
        Q = np.atleast_2d(Q)
        if self.problem.root_joint == "freeflyer":
            return Q[:, :3].copy()
        return np.column_stack([Q[:, 0], Q[:, 1], np.full(len(Q), self.floor_height)])

    def _markers(self) -> None:
        for name, q, color in (
            ("start", self.problem.q_start, BLUE),
            ("goal", self.problem.q_goal, GREEN),
        ):
            if q is None:
                continue
            node = self.vis[f"{self.prefix}/markers/{name}"]
            node.set_object(mg.Sphere(0.03), mg.MeshLambertMaterial(color=color))
            node.set_transform(mt.translation_matrix(self.positions(q)[0]))
            self.legend.set(f"markers/{name}", LegendEntry(name, (css(color),), "dot"))

    def _robot_legend(self, detail: str = "") -> None:
        name = self.problem.robot.urdf.stem
        self.legend.set(
            "robot", LegendEntry(f"robot ({name})", (self._robot_swatch,), detail=detail)
        )

    def _framing_camera(self) -> Camera:
        """The problem's bounds and the robot at its start, seen from above one corner (from
        higher up for robots on the floor, whose obstacles are walls)."""
        space, radius = self.problem.space, float(self.problem.radius)
        corners = self.positions(np.vstack([space.lower, space.upper]))
        start = self.positions(self.problem.q_start)[0]
        lower = np.minimum(corners.min(axis=0), start - radius)
        upper = np.maximum(corners.max(axis=0), start + radius)
        planar = self.problem.root_joint != "freeflyer"
        return frame_box(lower, upper, TOP_VIEW if planar else CORNER_VIEW)

    def set_camera(self, target: np.ndarray, position: np.ndarray) -> None:
        """Look at ``target`` from ``position`` (world frame, z up); the live viewer keeps
        looking at the origin (meshcat 0.3.2 has no orbit-target command), the replay page
        looks at ``target``.

        (``MeshcatVisualizer.setCameraPosition`` is broken with meshcat 0.3.2.)
        """
        self.camera = Camera(
            tuple(map(float, np.asarray(target, dtype=float))),
            tuple(map(float, np.asarray(position, dtype=float))),
        )
        self.camera.apply(self.vis)

    # -- robot -----------------------------------------------------------------------------
    def show(self, q: np.ndarray) -> None:
        """Place the robot at configuration ``q``."""
        self.pin_viewer.display(np.asarray(q, dtype=float))

    # -- tree ------------------------------------------------------------------------------
    def update_tree(self, tree: Tree, name: str = "tree", color: int = GREY) -> int:
        """Append the edges added to ``tree`` since the last call; returns how many."""
        sent = self._tree_chunks.setdefault(name, [])
        start = sum(sent) + 1
        if start >= len(tree):
            return 0
        child = np.arange(start, len(tree))
        parent = tree.parents[child]
        segments = _segments(
            self.positions(tree.nodes[parent]), self.positions(tree.nodes[child]), None, color
        )
        self.vis[f"{self.prefix}/{name}/chunk{len(sent)}"].set_object(segments)
        sent.append(len(child))
        self.legend.set(
            f"trees/{name}",
            LegendEntry(f"{name} (live)", (css(color),), "line", f"{sum(sent)} edges"),
        )
        return len(child)

    def show_tree(
        self, tree: Tree, name: str = "tree", color_by: str | None = "collisions"
    ) -> None:
        """Redraw the whole tree in one geometry, coloured by a label.

        ``color_by``: ``"collisions"`` (collisions met extending each node, log scale),
        ``"goal_distance"``, ``"iteration"`` (age) or ``None`` (grey).
        """
        if color_by is not None and color_by not in TREE_LABELS:
            raise ValueError(f"color_by {color_by!r} not in {sorted(TREE_LABELS)} or None")
        self.vis[f"{self.prefix}/{name}"].delete()
        self.legend.remove(f"trees/{name}")
        self._tree_chunks[name] = [len(tree) - 1]
        if len(tree) < 2:
            return
        parent, child = tree.edges()
        colors = None
        entry = LegendEntry(name, (css(GREY),), "line", f"{len(child)} edges")
        if color_by is not None:
            values = {
                "collisions": tree.collisions,
                "goal_distance": tree.goal_distance,
                "iteration": tree.iteration,
            }[color_by][: len(tree)]
            log_scale = color_by == "collisions"
            colors = colormap(np.log1p(values) if log_scale else values)[child]
            finite = values[np.isfinite(values)]
            span = (
                f"{_number(finite.min())} → {_number(finite.max())}"
                if finite.size
                else "not computed by this planner"
            )
            unknown = ", grey: not computed" if 0 < finite.size < values.size else ""
            entry = LegendEntry(
                f"{name}: {TREE_LABELS[color_by]}",
                colormap_css(),
                "gradient",
                f"{span}{' (log scale)' if log_scale else ''}{unknown}, {len(child)} edges",
            )
        segments = _segments(
            self.positions(tree.nodes[parent]), self.positions(tree.nodes[child]), colors, GREY
        )
        self.vis[f"{self.prefix}/{name}/chunk0"].set_object(segments)
        self.legend.set(f"trees/{name}", entry)

    # -- paths and forces ------------------------------------------------------------------
    def show_path(
        self,
        path: Path | np.ndarray,
        name: str = "solution",
        color: int = ORANGE,
        step: float = 0.02,
    ) -> None:
        """Draw a path (its root positions every ``step``) as a polyline."""
        Q = path.sample(step) if isinstance(path, Path) else np.atleast_2d(path)
        points = self.positions(Q)
        self.vis[f"{self.prefix}/{name}"].set_object(
            _segments(points[:-1], points[1:], None, color, width=4.0)
            if len(points) > 1
            else mg.Sphere(0.01)
        )
        detail = f"length {_number(path.length)}" if isinstance(path, Path) else ""
        label = "solution path" if name == "solution" else name
        self.legend.set(f"paths/{name}", LegendEntry(label, (css(color),), "line", detail))

    def show_user_path(self, Q: np.ndarray, colliding: np.ndarray, name: str = "user") -> None:
        """The user's path: green segments, red where the user's configuration collides."""
        Q = np.atleast_2d(Q)
        if len(Q) < 2:
            return
        colliding = np.asarray(colliding, dtype=bool)
        bad = colliding[:-1] | colliding[1:]
        colors = np.where(bad[:, None], [_COLLIDING_RGB], [_FREE_RGB])
        points = self.positions(Q)
        self.vis[f"{self.prefix}/{name}"].set_object(
            _segments(points[:-1], points[1:], colors, GREEN, width=3.0)
        )
        key = f"paths/{name}"
        self.legend.remove(key)
        if not bad.all():
            self.legend.set(
                f"{key}/free",
                LegendEntry("user's path (collision free)", (css(_FREE_RGB),), "line"),
            )
        if bad.any():
            self.legend.set(
                f"{key}/colliding",
                LegendEntry(
                    "user's path through obstacles",
                    (css(_COLLIDING_RGB),),
                    "line",
                    f"{_percent(bad.mean())} of it",
                ),
            )

    def show_arrow(
        self,
        name: str,
        origin: np.ndarray,
        vector: np.ndarray,
        color: int,
        radius: float = 0.008,
        label: str | None = None,
    ) -> None:
        """An arrow (cylinder + cone, one transform) from ``origin`` along ``vector`` (3-D);
        ``label`` in the legend (default: :data:`ARROW_LABELS` of ``name``, else ``name``)."""
        node = self.vis[f"{self.prefix}/arrows/{name}"]
        vector = np.asarray(vector, dtype=float)
        length = float(np.linalg.norm(vector))
        if length < 1e-9:
            self._set_visible(name, node, False)
            self.legend.remove(f"arrows/{name}")
            return
        head = min(0.3 * length, 6 * radius)
        material = mg.MeshLambertMaterial(color=color)
        # meshcat cylinders are along y: rotate y onto the arrow direction
        node["shaft"].set_object(mg.Cylinder(length - head, radius), material)
        node["shaft"].set_transform(mt.translation_matrix([0, (length - head) / 2, 0]))
        node["head"].set_object(
            mg.Cylinder(head, radiusTop=0.0, radiusBottom=2.5 * radius), material
        )
        node["head"].set_transform(mt.translation_matrix([0, length - head / 2, 0]))
        y = np.array([0.0, 1.0, 0.0])
        d = vector / length
        axis = np.cross(y, d)
        angle = float(np.arctan2(np.linalg.norm(axis), y @ d))
        R = mt.rotation_matrix(angle, axis if np.linalg.norm(axis) > 1e-9 else [1.0, 0.0, 0.0])
        node.set_transform(mt.translation_matrix(origin) @ R)
        self._set_visible(name, node, True)
        text = label if label is not None else ARROW_LABELS.get(name, name)
        self.legend.set(f"arrows/{name}", LegendEntry(text, (css(color),), "arrow"))

    def _set_visible(self, name: str, node, visible: bool) -> None:
        # the server appends every set_property to the page: send only the changes
        if self._arrow_visible.get(name) != visible:
            node.set_property("visible", visible)
            self._arrow_visible[name] = visible

    # -- replay ----------------------------------------------------------------------------
    def animate(
        self, path: Path, duration: float | None = None, fps: int = 30, speed: float = 0.5
    ) -> CompactAnimation:
        """Key the robot along ``path`` (at ``speed`` metric units/s unless ``duration``);
        returns what was sent (see :mod:`.keyframes`)."""
        duration = duration if duration is not None else max(path.length / speed, 1.0)
        frames = max(2, int(np.ceil(duration * fps)) + 1)
        Q = path.eval_many(np.linspace(0.0, path.length, frames))
        pv = self.pin_viewer
        robot = [
            pv.visual_model.geometryObjects[pv.visual_model.getGeometryId(n)]
            for n in self.robot_visual_names
        ]
        self.show(Q[0])  # static transforms = frame 0 (static tracks are left out)
        tolerance = self.keyframe_tolerance * float(self.problem.radius)
        self.animation = pv.animation(Q, fps, tolerance, robot)
        self.vis.set_animation(self.animation, play=False)
        self._robot_legend(
            f"moving along the solution, {(frames - 1) / fps:.1f} s "
            "(replay: Open Controls › Animations)"
        )
        return self.animation

    def static_html(self, autoplay: bool = True) -> str:
        """The current scene as one standalone HTML page: meshcat's static page with the
        camera target, the legend and, if ``autoplay``, the animation playing on load."""
        return standalone_page(self.vis.static_html(), self.legend, self.camera, autoplay)

    def save_html(self, file: str | FilePath, autoplay: bool = True) -> FilePath:
        """Write the standalone HTML replay to ``file``; returns its path."""
        file = FilePath(file)
        file.parent.mkdir(parents=True, exist_ok=True)
        file.write_text(self.static_html(autoplay=autoplay))
        log.info("wrote %s", file)
        return file

    def url(self) -> str:
        return self.vis.url()
