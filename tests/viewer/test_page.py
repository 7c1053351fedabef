"""The standalone page: camera target and autoplay installed before any scene command runs,
the legend before ``</body>``, nothing added when nothing is asked."""

from __future__ import annotations

import numpy as np
import pytest

from hpp_irrt.viewer.legend import LEGEND_ID, Legend, LegendEntry
from hpp_irrt.viewer.page import AUTOPLAY_ID, CAMERA_ID, Camera, frame_box, standalone_page

# the layout of meshcat 0.3.2's static page, shortened
MESHCAT_PAGE = """<!DOCTYPE html><html><head></head><body><div id="meshcat-pane"></div>
<script>/* main.min.js */</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
fetch("data:application/octet-binary;base64,AAAA").then(res => res.arrayBuffer());
</script>
</body></html>"""


def legend() -> Legend:
    out = Legend("hole")
    out.set("robot", LegendEntry("robot (cube)", ("#e8298c",)))
    return out


def test_autoplay_and_camera_scripts_run_before_the_first_command():
    camera = Camera((1.0, 2.0, 3.0), (4.0, 5.0, 6.0))
    html = standalone_page(MESHCAT_PAGE, legend(), camera, autoplay=True)
    viewer, fetch = html.index("new MeshCat.Viewer"), html.index("fetch(")
    assert viewer < html.index(f'id="{AUTOPLAY_ID}"') < fetch
    assert viewer < html.index(f'id="{CAMERA_ID}"') < fetch
    assert "play: true" in html
    # three.js is Y up: world (x, y, z) -> (x, z, -y)
    assert "var t=[1.0, 3.0, -2.0], p=[4.0, 6.0, -5.0]" in html
    assert html.index(f'id="{LEGEND_ID}"') < html.index("</body>")
    assert html.count("<script") == html.count("</script>")


def test_no_autoplay_no_camera_no_legend_leaves_the_page_as_it_was():
    assert standalone_page(MESHCAT_PAGE, Legend(), None, autoplay=False) == MESHCAT_PAGE
    html = standalone_page(MESHCAT_PAGE, legend(), None, autoplay=False)
    assert AUTOPLAY_ID not in html and CAMERA_ID not in html and LEGEND_ID in html


def test_an_unknown_page_layout_still_gets_the_scripts(caplog):
    page = "<html><body><script>var v = 1;</script></body></html>"
    html = standalone_page(page, None, Camera((0, 0, 0), (1, 1, 1)), autoplay=True)
    assert AUTOPLAY_ID in html and CAMERA_ID in html
    assert "not recognised" in caplog.text


@pytest.mark.parametrize("scale", [0.01, 1.0, 100.0])
def test_frame_box_sees_the_whole_box_at_any_scale(scale):
    lower, upper = scale * np.array([0.0, 0.0, 0.0]), scale * np.array([10.0, 8.0, 2.5])
    camera = frame_box(lower, upper)
    np.testing.assert_allclose(camera.target, 0.5 * (lower + upper))
    radius = 0.5 * np.linalg.norm(upper - lower)
    # the enclosing sphere fits in meshcat's 75 degree field of view, and not much more
    half_angle = np.degrees(np.arcsin(radius / camera.distance))
    assert 30.0 < half_angle <= 37.5
