"""meshcat viewer of the whole-body walking animation of the ``human`` model.

:class:`CharacterViewer` shows the character (its meshes, in the robot colour of
:mod:`.colors`), the scene's obstacles (lighter and translucent), the root path on the
floor and the footprints of the stance feet, and turns a walking animation into a meshcat
animation so that the standalone HTML replay (:meth:`CharacterViewer.save_html`) has
play / pause / time-scrub controls, a legend of what is drawn, a camera framing the walk
and, by default, starts playing on load.

The viewer does not depend on the locomotion stack (which uses it to save its replays): it
takes any ``character`` with a Pinocchio ``model`` and the ``urdf_path`` of its meshes
(:class:`hpp_irrt.locomotion.HumanModel`) and any animation with the attributes of
:class:`WalkAnimation` (:class:`hpp_irrt.locomotion.Animation`).

Size: the meshes go as indexed buffers and the keyframes are decimated within
``keyframe_tolerance`` (:mod:`.model_visualizer`, :mod:`.keyframes`); the footprints of
each foot are one mesh. meshcat animations key only position and quaternion: the mesh
scales are applied once by a static ``set_transform``, the animation moves nodes rigidly.

The viewer draws on a ``meshcat.Visualizer`` given to its constructor (e.g. the process's
shared one, :func:`hpp_irrt.viewer.shared_visualizer`); without one it starts a private
server (``zmq_url=None``) and kills it on :meth:`close` (also a context manager).
"""

from __future__ import annotations

import contextlib
import io
import logging
import os
import signal
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import meshcat
import meshcat.geometry as mg
import numpy as np
import pinocchio as pin

from .. import resources
from ..errors import ModelError
from .colors import ROBOT_RGBA, css, scene_rgba
from .keyframes import CompactAnimation
from .legend import Legend, LegendEntry
from .model_visualizer import IndexedMeshGeometry, ModelVisualizer, main_color, set_colors
from .page import TOP_VIEW, Camera, frame_box, standalone_page

log = logging.getLogger(__name__)

#: Colours of the left and right footprints and of the root path.
LEFT_FOOT = 0x3070E0
RIGHT_FOOT = 0xE04030
PATH_COLOR = 0x20A040


class Character(Protocol):
    """What the viewer needs of the character: its model and the URDF of its meshes."""

    model: pin.Model
    urdf_path: Path


class Step(Protocol):
    """A stance of foot ``foot`` (0 left, 1 right) at ``(x, y)``, heading ``yaw``."""

    foot: int
    x: float
    y: float
    yaw: float


class WalkAnimation(Protocol):
    """What the viewer needs of a walking animation: configurations of the character
    ``(F, nq)`` at ``fps``, the root ``(F, 3)`` (x, y, θ), the root path followed
    ``(N, 3)`` or None, and the footsteps."""

    configurations: np.ndarray
    fps: float
    root: np.ndarray
    root_path: np.ndarray | None
    footsteps: Sequence[Step]


@dataclass(frozen=True)
class CharacterViewerOptions:
    """``root`` meshcat node of the viewer; footprint size (m) along and across the foot and
    their forward offset from the ankle; whether to draw footprints and the root path;
    ``visual_color`` RGBA of the body meshes (None: the URDF's); ``translucent_scene``: draw
    obstacles lighter and translucent so that the character is seen through them;
    ``keyframe_tolerance`` (m): the largest displacement of a mesh vertex of the replay
    from the animation at any of its frames (keyframes within it are dropped);
    ``character_height`` (m): height framed by the camera."""

    root: str = "locomotion"
    footprint_length: float = 0.27
    footprint_width: float = 0.10
    footprint_offset: float = 0.07
    footprints: bool = True
    root_path: bool = True
    visual_color: tuple[float, float, float, float] | None = ROBOT_RGBA
    translucent_scene: bool = True
    keyframe_tolerance: float = 0.003
    character_height: float = 1.8


class CharacterViewer:
    """The walking character in meshcat (see the module docstring)."""

    def __init__(
        self,
        viewer: meshcat.Visualizer | None = None,
        human: Character | None = None,
        options: CharacterViewerOptions | None = None,
    ) -> None:
        if human is None:
            raise TypeError(
                "CharacterViewer needs the character: human=HumanModel() (from hpp_irrt.locomotion)"
            )
        self.options = options if options is not None else CharacterViewerOptions()
        self._owns_server = viewer is None
        if viewer is None:
            with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints its URL
                viewer = meshcat.Visualizer(zmq_url=None)
        self.vis = viewer
        self.human = human
        self.legend = Legend("hpp-irrt · walking animation")
        self.animation: CompactAnimation | None = None
        self._scene_count = 0
        self._camera: Camera | None = None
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
            raise ModelError(f"cannot load the meshes of {human.urdf_path}: {exc}") from exc
        self.visual_model = visual
        self.viz = ModelVisualizer(human.model, pin.GeometryModel(), visual)
        self.viz.initViewer(viewer=self.vis)
        color = None if self.options.visual_color is None else list(self.options.visual_color)
        self.viz.loadViewerModel(rootNodeName=f"{self.options.root}/human", visual_color=color)
        self._nodes = [self.viz.node(g) for g in visual.geometryObjects]
        self.display(pin.neutral(human.model))
        self._character_legend()

    def _character_legend(self, detail: str = "") -> None:
        color = self.options.visual_color
        swatch = css(color) if color is not None else main_color(self.visual_model.geometryObjects)
        name = self.human.model.name or Path(self.human.urdf_path).stem
        self.legend.set("human", LegendEntry(f"character ({name})", (swatch,), detail=detail))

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
        if self.options.translucent_scene:
            set_colors(geom, scene_rgba)
        self._scene_count += 1
        key = f"scene/{name or urdf.stem}_{self._scene_count}"
        viz = ModelVisualizer(model, pin.GeometryModel(), geom)
        viz.initViewer(viewer=self.vis)
        viz.loadViewerModel(rootNodeName=f"{self.options.root}/{key}")
        viz.display(pin.neutral(model))
        self.legend.set(
            key,
            LegendEntry(
                f"obstacles: {name or urdf.stem}",
                (main_color(geom.geometryObjects),),
                detail="(translucent)" if self.options.translucent_scene else "",
            ),
        )

    def display(self, q: np.ndarray) -> None:
        """Show the character at configuration ``q``."""
        self.viz.display(np.asarray(q, dtype=float))

    def set_camera(self, target: np.ndarray, position: np.ndarray) -> None:
        """Camera at ``position`` looking at ``target`` (world frame, Z up, metres).

        meshcat 0.3.2 has no command for the orbit target: the live viewer keeps looking at
        the origin (the camera is placed at ``position``), the HTML export sets the target
        with a line of script (:meth:`static_html`)."""
        self._camera = Camera(
            tuple(map(float, np.asarray(target, dtype=float))),
            tuple(map(float, np.asarray(position, dtype=float))),
        )
        self._camera.apply(self.vis)

    # ------------------------------------------------------------------ animation
    def load_animation(self, animation: WalkAnimation, play: bool = False) -> CompactAnimation:
        """Send ``animation`` as a meshcat animation, with the root path and footprints;
        returns what was sent (see :mod:`.keyframes`)."""
        opt = self.options
        if opt.root_path:
            self._draw_root_path(animation)
        if opt.footprints:
            self._draw_footprints(animation)
        Q = np.asarray(animation.configurations, dtype=float)
        self.display(Q[0])  # static transforms = frame 0 (static tracks are left out)
        self.animation = self.viz.animation(Q, animation.fps, opt.keyframe_tolerance)
        self._frame_camera(animation)
        self.vis.set_animation(self.animation, play=play, repetitions=1)
        self._character_legend(
            f"walking, {len(Q) / animation.fps:.1f} s (replay: Open Controls › Animations)"
        )
        log.info(
            "animation: %d frames, %d of %d keys sent (tolerance %.3g m)",
            len(Q),
            self.animation.keys,
            self.animation.original_keys,
            opt.keyframe_tolerance,
        )
        return self.animation

    def _draw_root_path(self, animation: WalkAnimation) -> None:
        pts = animation.root_path if animation.root_path is not None else animation.root
        xyz = np.zeros((3, pts.shape[0]), dtype=np.float32)
        xyz[:2] = pts[:, :2].T
        xyz[2] = 0.004
        self.vis[f"{self.options.root}/root_path"].set_object(
            mg.Line(mg.PointsGeometry(xyz), mg.LineBasicMaterial(color=PATH_COLOR, linewidth=2))
        )
        self.legend.set("root_path", LegendEntry("root path", (css(PATH_COLOR),), "line"))

    def _draw_footprints(self, animation: WalkAnimation) -> None:
        opt = self.options
        node = self.vis[f"{opt.root}/footprints"]
        node.delete()
        self.legend.remove("footprints")
        # a footprint is a flat rectangle: its 4 corners in the foot frame, 2 triangles
        half = 0.5 * np.array([opt.footprint_length, opt.footprint_width])
        corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * half
        corners[:, 0] += opt.footprint_offset
        for foot, (side, color) in enumerate((("left", LEFT_FOOT), ("right", RIGHT_FOOT))):
            steps = [s for s in animation.footsteps if s.foot == foot]
            if not steps:
                continue
            yaw = np.array([s.yaw for s in steps])
            c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
            x = np.array([st.x for st in steps])[:, None] + c * corners[:, 0] - s * corners[:, 1]
            y = np.array([st.y for st in steps])[:, None] + s * corners[:, 0] + c * corners[:, 1]
            vertices = np.stack([x, y, np.full_like(x, 0.003)], axis=-1).reshape(-1, 3)
            base = 4 * np.arange(len(steps))[:, None]
            faces = (base[:, None, :] + np.array([[0, 1, 2], [0, 2, 3]])[None]).reshape(-1, 3)
            material = mg.MeshLambertMaterial(color=color, opacity=0.6, transparent=True)
            node[side].set_object(IndexedMeshGeometry(vertices, faces), material)
            self.legend.set(
                f"footprints/{side}",
                LegendEntry(f"{side} footprints", (css(color),), detail=f"({len(steps)})"),
            )

    def _frame_camera(self, animation: WalkAnimation) -> None:
        xy = np.asarray(animation.root, dtype=float)[:, :2]
        lower = np.array([*xy.min(axis=0), 0.0])
        upper = np.array([*xy.max(axis=0), self.options.character_height])
        camera = frame_box(lower, upper, TOP_VIEW)
        self.set_camera(np.array(camera.target), np.array(camera.position))

    # ------------------------------------------------------------------ export
    def static_html(self, autoplay: bool = True) -> str:
        """The standalone page: meshcat's static page with the camera target, the legend
        and, if ``autoplay``, the animation playing on load (see :mod:`.page`)."""
        return standalone_page(self.vis.static_html(), self.legend, self._camera, autoplay)

    def save_html(self, path: str | Path, autoplay: bool = True) -> Path:
        """Write the standalone HTML replay of everything shown (with the animation)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(self.static_html(autoplay=autoplay))
        log.info("animation replay written to %s", path)
        return path
