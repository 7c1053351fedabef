"""The standalone HTML replay page: meshcat's static page plus camera, legend and autoplay.

``meshcat.Visualizer.static_html()`` returns one self-contained page: meshcat's viewer
script, then ``var viewer = new MeshCat.Viewer(...)`` followed by one ``fetch`` per scene
command (objects, transforms, the animation), each handled asynchronously. We add, right
after the viewer is created — so before any command is handled:

* the camera's orbit target (meshcat 0.3.2 has no command for it: the orbit controls look
  at the world origin, which frames nothing when a problem is not centred there);
* with autoplay, a wrapper of ``viewer.set_animation`` that forces ``play``, so that the
  animation starts on load without pressing "play" (the live viewer is not affected: the
  command itself still says ``play: false``);

and, before ``</body>``, the legend overlay (:class:`.legend.Legend`).
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass

import meshcat
import numpy as np

from .legend import Legend

log = logging.getLogger(__name__)

#: ``id`` of the script that starts the animation on load.
AUTOPLAY_ID = "hpp-irrt-autoplay"
#: ``id`` of the script that aims the camera.
CAMERA_ID = "hpp-irrt-camera"

_VIEWER_LINE = 'var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));'

#: Directions the camera looks from (towards the target): above a corner for free-flying
#: robots, nearly from above for robots on the floor among walls (less is hidden by them).
CORNER_VIEW = (0.55, -0.6, 0.45)
TOP_VIEW = (-0.15, -0.4, 1.0)

#: meshcat's default camera: vertical field of view (deg), far clipping plane.
_FOV_DEG = 75.0
_DEFAULT_FAR = 100.0


@dataclass(frozen=True)
class Camera:
    """A camera at ``position`` looking at ``target`` (world frame, Z up, problem units)."""

    target: tuple[float, float, float]
    position: tuple[float, float, float]

    @property
    def distance(self) -> float:
        return float(np.linalg.norm(np.subtract(self.position, self.target)))

    def apply(self, vis: meshcat.Visualizer) -> None:
        """Place meshcat's default camera (the live viewer keeps looking at the origin; the
        page built by :func:`standalone_page` also sets the target)."""
        vis["/Cameras/default"].set_transform(np.eye(4))
        camera = vis["/Cameras/default/rotated/<object>"]
        x, y, z = self.position
        camera.set_property("position", [float(x), float(z), float(-y)])  # three.js is Y up
        far = 4.0 * (self.distance + float(np.linalg.norm(self.target)))
        if far > _DEFAULT_FAR:  # large scenes (e.g. in centimetres) must not be clipped
            camera.set_property("far", far)

    def script(self) -> str:
        """The ``<script>`` that sets the orbit target and the camera position in the page."""
        t, p = (np.array([v[0], v[2], -v[1]]) for v in (self.target, self.position))
        return (
            f'<script id="{CAMERA_ID}">(function(){{'
            f"var t={json.dumps(t.round(5).tolist())}, p={json.dumps(p.round(5).tolist())};"
            "viewer.controls.target.set(t[0], t[1], t[2]);"
            "viewer.camera.position.set(p[0], p[1], p[2]);"
            "viewer.controls.update(); viewer.set_dirty();})();</script>"
        )


def frame_box(
    lower: np.ndarray, upper: np.ndarray, direction: tuple[float, float, float] = CORNER_VIEW
) -> Camera:
    """A camera looking at the centre of the box ``[lower, upper]`` from ``direction``, far
    enough for the box's enclosing sphere to fit in meshcat's field of view."""
    lower, upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    centre = 0.5 * (lower + upper)
    radius = max(0.5 * float(np.linalg.norm(upper - lower)), 1e-3)
    d = np.asarray(direction, dtype=float)
    distance = 1.05 * radius / np.sin(np.radians(0.5 * _FOV_DEG))
    position = centre + distance * d / np.linalg.norm(d)
    return Camera(tuple(map(float, centre)), tuple(map(float, position)))


def autoplay_script() -> str:
    """The ``<script>`` that makes the page's animation start on load."""
    return (
        f'<script id="{AUTOPLAY_ID}">(function(){{var load=viewer.set_animation.bind(viewer);'
        "viewer.set_animation=function(animations, options){"
        "load(animations, Object.assign({}, options || {}, {play: true}));};})();</script>"
    )


def standalone_page(
    html: str, legend: Legend | None = None, camera: Camera | None = None, autoplay: bool = False
) -> str:
    """meshcat's static ``html`` with the ``camera`` target, ``autoplay`` and the ``legend``."""
    early = (camera.script() if camera is not None else "") + (
        autoplay_script() if autoplay else ""
    )
    if early:
        i = html.find(_VIEWER_LINE)
        if i < 0:  # another meshcat version: still correct for the camera, late for autoplay
            log.warning("meshcat page layout not recognised: scripts appended at the end")
            html = _before_body_end(html, early)
        else:
            # close meshcat's script after the viewer line, add ours, reopen it for the commands
            j = i + len(_VIEWER_LINE)
            html = f"{html[:j]}</script>{early}<script>{html[j:]}"
    return _before_body_end(html, legend.html() if legend is not None else "")


def _before_body_end(html: str, text: str) -> str:
    if not text:
        return html
    i = html.rfind("</body>")
    return html[:i] + text + html[i:] if i >= 0 else html + text
