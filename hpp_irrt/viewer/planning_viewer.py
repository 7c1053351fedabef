"""meshcat view of a planning problem: scene, robot, tree, paths, pseudo-forces, replay.

Everything is drawn at the *root position* of configurations (the robot origin: x y z for
a free flyer, x y on the floor for planar robots). The tree is sent incrementally — each
:meth:`PlanningViewer.update_tree` call appends the edges added since the previous call as
a new ``LineSegments`` chunk, never resending old ones — and can be redrawn whole, coloured
by a label, with :meth:`PlanningViewer.show_tree`. :meth:`PlanningViewer.animate` keys the
robot's visual geometries along a path into a meshcat animation, and
:meth:`PlanningViewer.save_html` writes a standalone replay (``Visualizer.static_html()``).
"""

from __future__ import annotations

import logging
from pathlib import Path as FilePath

import meshcat
import meshcat.geometry as mg
import meshcat.transformations as mt
import numpy as np
import pinocchio as pin
from meshcat.animation import Animation
from pinocchio.visualize import MeshcatVisualizer

from ..model import build_visual_model
from ..planners.tree import Tree
from ..problem import Problem
from ..steering.path import Path
from .colors import colormap
from .server import shared_visualizer

log = logging.getLogger(__name__)

GREEN, RED, BLUE, ORANGE, GREY = 0x22AA22, 0xDD2222, 0x2255DD, 0xFF8800, 0x777777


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


class PlanningViewer:
    """Draws a :class:`~hpp_irrt.problem.Problem` and what planners make of it in meshcat.

    Args:
        problem: the problem to show.
        visualizer: a meshcat visualizer; default: the process's shared one
            (:func:`~hpp_irrt.viewer.server.shared_visualizer`).
        prefix: meshcat path under which everything is drawn (cleared first).
        floor_height: z of root positions of planar robots (m).
    """

    def __init__(
        self,
        problem: Problem,
        visualizer: meshcat.Visualizer | None = None,
        prefix: str = "hpp_irrt",
        floor_height: float = 0.02,
    ) -> None:
        self.problem = problem
        self.vis = visualizer if visualizer is not None else shared_visualizer()
        self.prefix = prefix
        self.floor_height = floor_height
        self.vis[prefix].delete()
        robot = problem.robot
        visual = build_visual_model(robot, problem.scene)
        self.robot_visual_names = [o.name for o in robot.visual_model.geometryObjects]
        self.pin_viewer = MeshcatVisualizer(robot.model, robot.collision_model, visual)
        self.pin_viewer.initViewer(viewer=self.vis)
        self.pin_viewer.loadViewerModel(rootNodeName=f"{prefix}/world")
        self._tree_chunks: dict[str, list[int]] = {}
        self.show(problem.q_start)
        self._markers()
        lower, upper = problem.space.lower, problem.space.upper
        centre = self.positions(0.5 * (lower + upper))[0]
        extent = float(np.linalg.norm(self.positions(upper)[0] - self.positions(lower)[0]))
        self.set_camera(centre, centre + extent * np.array([0.55, -0.6, 0.45]))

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

    def set_camera(self, target: np.ndarray, position: np.ndarray) -> None:
        """Orbit the default camera around ``target`` from ``position`` (world frame, z up).

        (``MeshcatVisualizer.setCameraPosition`` is broken with meshcat 0.3.2.)
        """
        target, position = np.asarray(target, dtype=float), np.asarray(position, dtype=float)
        self.vis["/Cameras/default"].set_transform(mt.translation_matrix(target))
        x, y, z = position - target  # three.js camera frame is y up
        self.vis["/Cameras/default/rotated/<object>"].set_property(
            "position", [float(x), float(z), float(-y)]
        )

    # -- robot -----------------------------------------------------------------------------
    def show(self, q: np.ndarray) -> None:
        """Place the robot at configuration ``q``."""
        self.pin_viewer.display(np.asarray(q, dtype=float))

    def _robot_transforms(self, q: np.ndarray) -> dict[str, np.ndarray]:
        pv = self.pin_viewer
        pin.forwardKinematics(pv.model, pv.data, q)
        pin.updateGeometryPlacements(pv.model, pv.data, pv.visual_model, pv.visual_data)
        transforms = {}
        for name in self.robot_visual_names:
            gid = pv.visual_model.getGeometryId(name)
            obj = pv.visual_model.geometryObjects[gid]
            T = pv.visual_data.oMg[gid].homogeneous.copy()
            T[:3, :3] = T[:3, :3] @ np.diag(obj.meshScale)
            transforms[pv.getViewerNodeName(obj, pin.GeometryType.VISUAL)] = T
        return transforms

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
        return len(child)

    def show_tree(
        self, tree: Tree, name: str = "tree", color_by: str | None = "collisions"
    ) -> None:
        """Redraw the whole tree in one geometry, coloured by a label.

        ``color_by``: ``"collisions"`` (collisions met extending each node),
        ``"goal_distance"``, ``"iteration"`` (age) or ``None`` (grey).
        """
        self.vis[f"{self.prefix}/{name}"].delete()
        self._tree_chunks[name] = [len(tree) - 1]
        if len(tree) < 2:
            return
        parent, child = tree.edges()
        colors = None
        if color_by is not None:
            values = {
                "collisions": tree.collisions,
                "goal_distance": tree.goal_distance,
                "iteration": tree.iteration,
            }[color_by][: len(tree)]
            colors = colormap(np.log1p(values) if color_by == "collisions" else values)[child]
        segments = _segments(
            self.positions(tree.nodes[parent]), self.positions(tree.nodes[child]), colors, GREY
        )
        self.vis[f"{self.prefix}/{name}/chunk0"].set_object(segments)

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

    def show_user_path(self, Q: np.ndarray, colliding: np.ndarray, name: str = "user") -> None:
        """The user's path: green segments, red where the user's configuration collides."""
        Q = np.atleast_2d(Q)
        if len(Q) < 2:
            return
        colliding = np.asarray(colliding, dtype=bool)
        bad = colliding[:-1] | colliding[1:]
        colors = np.where(bad[:, None], [[0.87, 0.13, 0.13]], [[0.13, 0.67, 0.13]])
        points = self.positions(Q)
        self.vis[f"{self.prefix}/{name}"].set_object(
            _segments(points[:-1], points[1:], colors, GREEN, width=3.0)
        )

    def show_arrow(
        self, name: str, origin: np.ndarray, vector: np.ndarray, color: int, radius: float = 0.008
    ) -> None:
        """An arrow (cylinder + cone, one transform) from ``origin`` along ``vector`` (3-D)."""
        node = self.vis[f"{self.prefix}/arrows/{name}"]
        vector = np.asarray(vector, dtype=float)
        length = float(np.linalg.norm(vector))
        if length < 1e-9:
            node.set_property("visible", False)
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
        node.set_property("visible", True)

    # -- replay ----------------------------------------------------------------------------
    def animate(
        self, path: Path, duration: float | None = None, fps: int = 30, speed: float = 0.5
    ) -> Animation:
        """Key the robot along ``path`` (at ``speed`` metric units/s unless ``duration``)."""
        duration = duration if duration is not None else max(path.length / speed, 1.0)
        frames = max(2, int(np.ceil(duration * fps)) + 1)
        Q = path.eval_many(np.linspace(0.0, path.length, frames))
        animation = Animation(default_framerate=fps)
        for k, q in enumerate(Q):
            with animation.at_frame(self.vis, k) as frame:
                for node, T in self._robot_transforms(q).items():
                    frame[node].set_transform(T)
        self.vis.set_animation(animation, play=False)
        return animation

    def static_html(self) -> str:
        """The current scene as one standalone HTML page."""
        return self.vis.static_html()

    def save_html(self, file: str | FilePath) -> FilePath:
        """Write the standalone HTML replay to ``file``; returns its path."""
        file = FilePath(file)
        file.parent.mkdir(parents=True, exist_ok=True)
        file.write_text(self.static_html())
        log.info("wrote %s", file)
        return file

    def url(self) -> str:
        return self.vis.url()
