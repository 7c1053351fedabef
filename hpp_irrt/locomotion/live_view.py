"""Views of an interactive locomotion session: live in meshcat, and a standalone HTML replay.

:class:`LiveView` shows, while the session runs, the character (every frame played, at
the animation's frame rate, by a player thread — so the next iteration plans while the
frames of the last one are shown), the user's target (a sphere, red while it is inside an
obstacle or out of bounds), the goal the character walks to (green: the target itself, or
the nearest free position), and the segment being walked (the Bézier path of the last
iteration, on the floor). Frames are played on the wall clock from the first one shown; a
session on the virtual clock runs ahead of them and the view catches up (or, with
``drop_late``, skips the frames already late).

:func:`save_session_html` writes the whole session as one meshcat animation with play and
scrub controls: the character, its footprints and root path, and the target and goal
markers keyed at every frame (sample-and-hold between iterations).
"""

from __future__ import annotations

import logging
import queue
import threading
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import meshcat.geometry as mg
import meshcat.transformations as mt
import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from .interactive import InteractiveLocomotion

log = logging.getLogger(__name__)

TARGET_FREE = 0x2060E0
TARGET_BLOCKED = 0xE03020
GOAL = 0x20B040
SEGMENT = 0xF0A020
MARKER_RADIUS = 0.08


def _markers(vis, root: str, legend) -> None:
    """The target and goal spheres (and their legend entries)."""
    from ..viewer.colors import css
    from ..viewer.legend import LegendEntry

    vis[f"{root}/target"].set_object(
        mg.Sphere(MARKER_RADIUS), mg.MeshLambertMaterial(color=TARGET_FREE)
    )
    vis[f"{root}/goal"].set_object(
        mg.Cylinder(0.01, 2 * MARKER_RADIUS), mg.MeshLambertMaterial(color=GOAL)
    )
    legend.set(
        "target",
        LegendEntry("target (the user's)", (css(TARGET_FREE), css(TARGET_BLOCKED))),
    )
    legend.set("goal", LegendEntry("goal (nearest free position)", (css(GOAL),)))


def _floor(xy: np.ndarray, height: float) -> np.ndarray:
    return mt.translation_matrix([float(xy[0]), float(xy[1]), height])


def _goal_transform(xy: np.ndarray) -> np.ndarray:
    # meshcat cylinders stand along y: lay it flat as a disc on the floor
    return _floor(xy, 0.005) @ mt.rotation_matrix(np.pi / 2, [1, 0, 0])


class LiveView:
    """The live meshcat view of a session (module docstring).

    Args:
        session: the :class:`~.interactive.InteractiveLocomotion` shown (its problem's
            scene is drawn).
        viewer: a ``meshcat.Visualizer`` (default: the process's shared one).
        drop_late: skip frames that are already late rather than play them all.
    """

    def __init__(
        self, session: InteractiveLocomotion, viewer: Any = None, drop_late: bool = False
    ) -> None:
        from ..viewer import CharacterViewer, CharacterViewerOptions, shared_visualizer

        vis = viewer if viewer is not None else shared_visualizer()
        options = CharacterViewerOptions(root="live", footprints=False, root_path=False)
        self.cv = CharacterViewer(vis, human=session.human, options=options)
        for urdf in session.problem.scene.urdfs:
            self.cv.show_scene(urdf)
        self.vis = vis
        self.root = options.root
        _markers(vis, self.root, self.cv.legend)
        self.drop_late = drop_late
        self._queue: queue.Queue = queue.Queue()
        self._done = threading.Event()
        self.shown = 0
        self.late = 0
        self._thread = threading.Thread(target=self._play, name="hpp-irrt-live-view", daemon=True)
        self._thread.start()
        session.view = self
        self.display_first(session)

    @property
    def url(self) -> str:
        return self.vis.url()

    def display_first(self, session: InteractiveLocomotion) -> None:
        q0 = session.q0
        self.vis[f"{self.root}/target"].set_transform(_floor(q0[:2], MARKER_RADIUS))
        self.vis[f"{self.root}/goal"].set_transform(_goal_transform(q0[:2]))

    def update(self, session: InteractiveLocomotion, block) -> None:
        """Queue the frames of ``block`` with the target, goal and segment of now."""
        resolved = session.resolved
        segment = session.segment
        points = None
        if segment is not None and len(segment) > 1:
            s = np.linspace(0.0, segment.length, max(2, int(segment.length / 0.05)))
            points = segment.eval_many(s)[:, :2]
        self._queue.put((block.times.copy(), block.configurations.copy(), resolved, points))

    def _play(self) -> None:
        start_wall = None
        start_t = 0.0
        while not self._done.is_set():
            try:
                times, configurations, resolved, points = self._queue.get(timeout=0.1)
            except queue.Empty:
                continue
            if start_wall is None:
                start_wall, start_t = time.perf_counter(), float(times[0])
            self._show_markers(resolved, points)
            for t, q in zip(times, configurations, strict=True):
                delay = start_wall + (t - start_t) - time.perf_counter()
                if delay > 0:
                    time.sleep(delay)
                elif self.drop_late and delay < -0.1:
                    self.late += 1
                    continue
                self.cv.display(q)
                self.shown += 1
            self._queue.task_done()

    def _show_markers(self, resolved, points) -> None:
        if resolved is not None:
            blocked = resolved.status != "free"
            color = TARGET_BLOCKED if blocked else TARGET_FREE
            node = self.vis[f"{self.root}/target"]
            node.set_object(mg.Sphere(MARKER_RADIUS), mg.MeshLambertMaterial(color=color))
            node.set_transform(_floor(resolved.target, MARKER_RADIUS))
            if resolved.goal is not None:
                self.vis[f"{self.root}/goal"].set_transform(_goal_transform(resolved.goal))
        if points is not None:
            xyz = np.zeros((3, len(points)), dtype=np.float32)
            xyz[:2] = points.T
            xyz[2] = 0.01
            self.vis[f"{self.root}/segment"].set_object(
                mg.Line(mg.PointsGeometry(xyz), mg.LineBasicMaterial(color=SEGMENT, linewidth=3))
            )

    def finish(self, session: InteractiveLocomotion, timeout: float = 120.0) -> None:
        """Wait until every frame queued has been shown."""
        deadline = time.perf_counter() + timeout
        while self._queue.unfinished_tasks and time.perf_counter() < deadline:
            time.sleep(0.02)

    def close(self) -> None:
        self._done.set()
        self._thread.join(timeout=2.0)


def _per_frame(session: InteractiveLocomotion, times: np.ndarray) -> tuple[np.ndarray, ...]:
    """Target and goal positions and the target's status at every frame time (the
    iteration's, held until the next one)."""
    t = np.array([x[0] for x in session.targets])
    target = np.array([x[1] for x in session.targets])
    goal = np.array([x[2] if x[2] is not None else x[1] for x in session.targets])
    blocked = np.array([x[3] != "free" for x in session.targets])
    k = np.clip(np.searchsorted(t, times, side="right") - 1, 0, len(t) - 1)
    return target[k], goal[k], blocked[k]


def save_session_html(
    session: InteractiveLocomotion, path: str | Path, autoplay: bool = True
) -> Path:
    """The standalone HTML replay of everything the session played (module docstring)."""
    from ..viewer import CharacterViewer
    from ..viewer.legend import LegendEntry

    animation = session.animation()
    with CharacterViewer(human=session.human) as cv:
        for urdf in session.problem.scene.urdfs:
            cv.show_scene(urdf)
        compact = cv.load_animation(animation)
        root = cv.options.root
        _markers(cv.vis, root, cv.legend)
        if session.targets:
            target, goal, blocked = _per_frame(session, animation.times)
            frames = len(animation.times)
            identity = np.repeat(np.eye(3)[None], frames, 0)
            lift = np.column_stack([target, np.full(frames, MARKER_RADIUS)])
            flat = np.column_stack([goal, np.full(frames, 0.005)])
            disc = np.repeat(_goal_transform(np.zeros(2))[None, :3, :3], frames, 0)
            for name, position, rotation in (("target", lift, identity), ("goal", flat, disc)):
                node = cv.vis[f"{root}/{name}"]
                node.set_transform(_floor(position[0, :2], float(position[0, 2])))
                compact.add_node(node.path.lower(), position, rotation, MARKER_RADIUS)
            share = 100.0 * float(blocked.mean())
            cv.legend.set(
                "target",
                LegendEntry(
                    "target (the user's)",
                    ("#2060e0",),
                    detail=f"(inside an obstacle {share:.0f} % of the time)",
                ),
            )
            cv.vis.set_animation(compact, play=False, repetitions=1)
        summary = session.record()["summary"]
        cv.legend.set(
            "session",
            LegendEntry(
                "interactive session",
                ("#888888",),
                detail=(
                    f"{summary['duration']:.0f} s, {summary['distance']:.1f} m walked, "
                    f"{summary['iterations']} iterations"
                ),
            ),
        )
        return cv.save_html(path, autoplay=autoplay)
