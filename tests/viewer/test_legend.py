"""The legend: entries by key, removal of a key and its children, escaped HTML."""

from __future__ import annotations

import re

import pytest

from hpp_irrt.viewer.legend import LEGEND_ID, Legend, LegendEntry


def keys_in(html: str) -> list[str]:
    return re.findall(r'<li data-key="([^"]+)"', html)


def test_entries_keep_their_first_place_and_are_replaced_in_place():
    legend = Legend("title")
    legend.set("robot", LegendEntry("robot", ("#ff0000",)))
    legend.set("trees/tree", LegendEntry("tree", ("#777777",), "line"))
    legend.set("robot", LegendEntry("robot, moving", ("#ff0000",)))
    assert list(legend.entries()) == ["robot", "trees/tree"]
    assert legend.entries()["robot"].label == "robot, moving"
    assert keys_in(legend.html()) == ["robot", "trees/tree"]
    legend.remove("robot")  # hidden, then shown again: back in its place
    legend.set("arrows/Fa", LegendEntry("Fa", ("#dd2222",), "arrow"))
    legend.set("robot", LegendEntry("robot", ("#ff0000",)))
    assert keys_in(legend.html()) == ["robot", "trees/tree", "arrows/Fa"]


def test_removing_a_key_removes_its_children_only():
    legend = Legend()
    for key in ("paths/user/free", "paths/user/colliding", "paths/username", "paths/solution"):
        legend.set(key, LegendEntry(key, ("#000000",), "line"))
    legend.remove("paths/user")
    assert list(legend.entries()) == ["paths/username", "paths/solution"]
    legend.remove("absent")  # nothing to remove: no error
    assert len(legend) == 2


def test_html_escapes_labels_and_shows_colours_and_details():
    legend = Legend("<b>problem</b>")
    legend.set("t", LegendEntry("a < b & c", ("#000000", "#ffffff"), "gradient", detail="0 → 5"))
    html = legend.html()
    assert f'<div id="{LEGEND_ID}">' in html
    assert "&lt;b&gt;problem&lt;/b&gt;" in html and "<b>problem" not in html
    assert "a &lt; b &amp; c" in html and "0 → 5" in html
    assert "linear-gradient(to right,#000000,#ffffff)" in html
    assert 'data-colors="#000000 #ffffff"' in html


def test_an_empty_legend_adds_nothing_to_the_page():
    assert Legend("title").html() == ""


def test_bad_entries_are_refused():
    with pytest.raises(ValueError, match="kind 'zigzag'"):
        LegendEntry("x", ("#000000",), "zigzag")
    with pytest.raises(ValueError, match="no colour"):
        LegendEntry("x", ())
