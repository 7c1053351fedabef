"""meshcat viewer of the whole-body walking animation of the ``human`` model.

:class:`CharacterViewer` shows the character (Pinocchio's ``MeshcatVisualizer`` loads its
meshes), the scene's obstacles, the root path on the floor and the footprints of the stance
feet, and turns an :class:`hpp_irrt.locomotion.Animation` into a meshcat animation
(``meshcat.animation.Animation``: position and quaternion keys of every mesh node, at the
animation's frame rate) so that the standalone HTML replay (:meth:`save_html`, from
``Visualizer.static_html()``) has play / pause / time-scrub controls.

meshcat animations key only position and quaternion: the mesh scales are applied once by a
static ``set_transform`` (three.js decomposes it into position, quaternion and scale), the
animation then moves the nodes rigidly.

The viewer draws on a ``meshcat.Visualizer`` given to its constructor (e.g. the process's
shared one, :func:`hpp_irrt.viewer.shared_visualizer`); without one it starts a private
server (``zmq_url=None``) and kills it on :meth:`close` (also a context manager).
"""

from __future__ import annotations

import contextlib
import io
import json
import logging
import os
import signal
from dataclasses import dataclass
from pathlib import Path

import meshcat
import meshcat.animation
import meshcat.geometry as mg
import meshcat.transformations as mt
import numpy as np
import pinocchio as pin
from pinocchio.visualize import MeshcatVisualizer

from .. import resources
from ..locomotion.animation import Animation
from ..locomotion.errors import HumanModelError
from ..locomotion.human import HumanModel

log = logging.getLogger(__name__)

#: Colours of the left and right footprints and of the root path.
LEFT_FOOT = 0x3070E0
RIGHT_FOOT = 0xE04030
PATH_COLOR = 0x20A040


@dataclass(frozen=True)
class CharacterViewerOptions:
    """``root`` meshcat node of the viewer; footprint size (m) along and across the foot and
    their forward offset from the ankle; whether to draw footprints and the root path;
    ``visual_color`` RGBA of the body meshes (None: the URDF's)."""

    root: str = "locomotion"
    footprint_length: float = 0.27
    footprint_width: float = 0.10
    footprint_offset: float = 0.07
    footprints: bool = True
    root_path: bool = True
    visual_color: tuple[float, float, float, float] | None = (0.82, 0.72, 0.62, 1.0)


class CharacterViewer:
    """The walking character in meshcat (see the module docstring)."""

    def __init__(
        self,
        viewer: meshcat.Visualizer | None = None,
        human: HumanModel | None = None,
        options: CharacterViewerOptions | None = None,
    ) -> None:
        self.options = options if options is not None else CharacterViewerOptions()
        self._owns_server = viewer is None
        if viewer is None:
            with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints its URL
                viewer = meshcat.Visualizer(zmq_url=None)
        self.vis = viewer
        self.human = human if human is not None else HumanModel()
        self._scene_count = 0
        self._camera: tuple[np.ndarray, np.ndarray] | None = None
        self._load_character()

    # ------------------------------------------------------------------ lifecycle
    def close(self) -> None:
        """Kill the private meshcat server, if this viewer started one."""
        if not self._owns_server:
            return
        self._owns_server = False
        window = self.vis.window
        proc = getattr(window, "server_proc", None)
        if proc is not None and proc.poll() is None:
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(proc.pid, signal.SIGTERM)
            try:
                proc.wait(timeout=5)
            except Exception:  # noqa: BLE001 - last resort
                with contextlib.suppress(ProcessLookupError):
                    proc.kill()
                    proc.wait(timeout=5)
        with contextlib.suppress(Exception):
            window.zmq_socket.close(linger=0)

    def __enter__(self) -> CharacterViewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ models
    def _load_character(self) -> None:
        human = self.human
        try:
            visual = pin.buildGeomFromUrdf(
                human.model,
                str(human.urdf_path),
                pin.GeometryType.VISUAL,
                package_dirs=[str(p) for p in resources.package_dirs()],
            )
        except Exception as exc:  # missing meshes
            raise HumanModelError(f"cannot load the meshes of {human.urdf_path}: {exc}") from exc
        self.visual_model = visual
        self.viz = MeshcatVisualizer(human.model, pin.GeometryModel(), visual)
        self.viz.initViewer(viewer=self.vis)
        color = None if self.options.visual_color is None else list(self.options.visual_color)
        self.viz.loadViewerModel(rootNodeName=f"{self.options.root}/human", visual_color=color)
        self._nodes = [
            self.viz.getViewerNodeName(g, pin.GeometryType.VISUAL) for g in visual.geometryObjects
        ]
        self.display(human.neutral())

    def show_scene(self, urdf: str | Path, name: str | None = None) -> None:
        """Draw the obstacles of a scene URDF (its visual geometry, else its collision one)."""
        urdf = Path(urdf)
        dirs = [str(p) for p in resources.package_dirs()] + [str(urdf.parent)]
        model = pin.buildModelFromUrdf(str(urdf))
        geom = pin.buildGeomFromUrdf(model, str(urdf), pin.GeometryType.VISUAL, package_dirs=dirs)
        if len(geom.geometryObjects) == 0:
            geom = pin.buildGeomFromUrdf(
                model, str(urdf), pin.GeometryType.COLLISION, package_dirs=dirs
            )
        self._scene_count += 1
        node = f"{self.options.root}/scene/{name or urdf.stem}_{self._scene_count}"
        viz = MeshcatVisualizer(model, pin.GeometryModel(), geom)
        viz.initViewer(viewer=self.vis)
        viz.loadViewerModel(rootNodeName=node)
        viz.display(pin.neutral(model))

    def display(self, q: np.ndarray) -> None:
        """Show the character at configuration ``q``."""
        self.viz.display(np.asarray(q, dtype=float))

    def set_camera(self, target: np.ndarray, position: np.ndarray) -> None:
        """Camera at ``position`` looking at ``target`` (world frame, Z up, metres).

        meshcat 0.3.2 has no command for the orbit target: the live viewer keeps looking at
        the origin (the camera is placed at ``position``), the HTML export sets the target
        with a line of script (:meth:`static_html`)."""
        self._camera = (np.asarray(target, dtype=float), np.asarray(position, dtype=float))
        self.vis["/Cameras/default"].set_transform(np.eye(4))
        x, y, z = self._camera[1]
        self.vis["/Cameras/default/rotated/<object>"].set_property(
            "position", [float(x), float(z), float(-y)]
        )

    # ------------------------------------------------------------------ animation
    def _transforms(self, q: np.ndarray) -> list[np.ndarray]:
        model, data = self.human.model, self.viz.data
        pin.forwardKinematics(model, data, q)
        pin.updateGeometryPlacements(model, data, self.visual_model, self.viz.visual_data)
        return [m.homogeneous for m in self.viz.visual_data.oMg]

    def load_animation(self, animation: Animation, play: bool = False) -> None:
        """Send ``animation`` as a meshcat animation, with the root path and footprints."""
        opt = self.options
        if opt.root_path:
            self._draw_root_path(animation)
        if opt.footprints:
            self._draw_footprints(animation)
        self.display(animation.configurations[0])
        anim = meshcat.animation.Animation(default_framerate=animation.fps)
        for k, q in enumerate(animation.configurations):
            with anim.at_frame(self.vis, k) as frame:
                for node, tf in zip(self._nodes, self._transforms(q), strict=True):
                    frame[node].set_transform(tf)
        self._frame_camera(animation)
        self.vis.set_animation(anim, play=play, repetitions=1)

    def _draw_root_path(self, animation: Animation) -> None:
        pts = animation.root_path if animation.root_path is not None else animation.root
        xyz = np.zeros((3, pts.shape[0]), dtype=np.float32)
        xyz[:2] = pts[:, :2].T
        xyz[2] = 0.004
        self.vis[f"{self.options.root}/root_path"].set_object(
            mg.Line(mg.PointsGeometry(xyz), mg.LineBasicMaterial(color=PATH_COLOR, linewidth=2))
        )

    def _draw_footprints(self, animation: Animation) -> None:
        opt = self.options
        node = self.vis[f"{opt.root}/footprints"]
        node.delete()
        box = mg.Box([opt.footprint_length, opt.footprint_width, 0.004])
        mats = [
            mg.MeshLambertMaterial(color=LEFT_FOOT, opacity=0.6, transparent=True),
            mg.MeshLambertMaterial(color=RIGHT_FOOT, opacity=0.6, transparent=True),
        ]
        for i, step in enumerate(animation.footsteps):
            c, s = np.cos(step.yaw), np.sin(step.yaw)
            tf = mt.rotation_matrix(step.yaw, [0, 0, 1])
            tf[:3, 3] = [
                step.x + c * opt.footprint_offset,
                step.y + s * opt.footprint_offset,
                0.002,
            ]
            node[f"{i:04d}"].set_object(box, mats[step.foot])
            node[f"{i:04d}"].set_transform(tf)

    def _frame_camera(self, animation: Animation) -> None:
        xy = animation.root[:, :2]
        lo, hi = xy.min(axis=0), xy.max(axis=0)
        centre = np.array([*(0.5 * (lo + hi)), 0.8])
        extent = max(float(np.max(hi - lo)), 2.0)
        self.set_camera(centre, centre + np.array([-0.25, -0.55, 1.0]) * extent)

    # ------------------------------------------------------------------ export
    def static_html(self) -> str:
        """``Visualizer.static_html()`` plus a script aiming the camera (see :meth:`set_camera`)."""
        html = self.vis.static_html()
        if self._camera is None:
            return html
        t, p = (np.array([v[0], v[2], -v[1]]) for v in self._camera)  # three.js is Y up
        target, position = json.dumps(t.round(4).tolist()), json.dumps(p.round(4).tolist())
        script = (
            f"<script>(function(){{var t={target}, p={position};"
            "viewer.controls.target.set(t[0], t[1], t[2]);"
            "viewer.camera.position.set(p[0], p[1], p[2]);"
            "viewer.controls.update(); viewer.set_dirty();})();</script>"
        )
        i = html.rfind("</body>")
        return html[:i] + script + html[i:] if i >= 0 else html + script

    def save_html(self, path: str | Path) -> Path:
        """Write the standalone HTML replay of everything shown (with the animation)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(self.static_html())
        log.info("animation replay written to %s", path)
        return path
