"""The legend of a viewer: what each colour on screen means, kept in step with what was drawn.

A viewer records one :class:`LegendEntry` per thing it draws (keyed by what it drew, e.g.
the meshcat node of a tree) and removes it when the thing is deleted or hidden, so that the
legend of a standalone HTML replay (:meth:`Legend.html`, an overlay injected into the page
by :mod:`.page`) describes exactly the scene it sits on — the tree's colour map with the
range of its label, the user's path only if one was drawn, its red part only if the user
went through obstacles, the pseudo-force arrows only while they are shown.
"""

from __future__ import annotations

import html
from dataclasses import dataclass

#: ``id`` of the legend's ``<div>`` in the page.
LEGEND_ID = "hpp-irrt-legend"

#: Swatch shapes: a filled square (objects), a bar (lines and paths), an arrow, a dot
#: (markers), a gradient (colour maps).
KINDS = ("box", "line", "arrow", "dot", "gradient")


@dataclass(frozen=True)
class LegendEntry:
    """One line of the legend: a swatch of ``colors`` (CSS colours; a gradient low to high
    for ``kind="gradient"``), a ``label`` and an optional ``detail`` (e.g. a value range)."""

    label: str
    colors: tuple[str, ...]
    kind: str = "box"
    detail: str = ""

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"legend entry {self.label!r}: kind {self.kind!r} not in {KINDS}")
        if not self.colors:
            raise ValueError(f"legend entry {self.label!r} has no colour")


class Legend:
    """Legend entries by key, shown in the order in which each key was first set (a thing
    hidden and shown again, like a pseudo-force arrow, keeps its place)."""

    def __init__(self, title: str = "") -> None:
        self.title = title
        self._entries: dict[str, LegendEntry] = {}
        self._rank: dict[str, int] = {}

    def set(self, key: str, entry: LegendEntry) -> None:
        """Add or replace the entry of ``key``."""
        self._rank.setdefault(key, len(self._rank))
        self._entries[key] = entry

    def remove(self, key: str) -> None:
        """Forget ``key`` and every key below it (``key/...``), if present."""
        for k in [k for k in self._entries if k == key or k.startswith(key + "/")]:
            del self._entries[k]

    def entries(self) -> dict[str, LegendEntry]:
        """A copy of the entries, by key, in display order."""
        return {k: self._entries[k] for k in sorted(self._entries, key=self._rank.__getitem__)}

    def __len__(self) -> int:
        return len(self._entries)

    def html(self) -> str:
        """The legend as a fixed overlay ``<div>`` (empty string when there is no entry)."""
        if not self._entries:
            return ""
        rows = "".join(_row(key, e) for key, e in self.entries().items())
        title = f'<div class="title">{html.escape(self.title)}</div>' if self.title else ""
        return f'<style>{_CSS}</style><div id="{LEGEND_ID}">{title}<ul>{rows}</ul></div>'


def _swatch(entry: LegendEntry) -> str:
    c = entry.colors
    if entry.kind == "gradient":
        style = f"background:linear-gradient(to right,{','.join(c)})"
    elif entry.kind == "arrow":
        return f'<span class="sw arrow" style="color:{c[0]}">&#10230;</span>'
    else:
        style = f"background:{c[0]}"
    return f'<span class="sw {entry.kind}" style="{style}"></span>'


def _row(key: str, entry: LegendEntry) -> str:
    detail = f' <span class="detail">{html.escape(entry.detail)}</span>' if entry.detail else ""
    return (
        f'<li data-key="{html.escape(key)}" data-colors="{" ".join(entry.colors)}">'
        f"{_swatch(entry)}{html.escape(entry.label)}{detail}</li>"
    )


_CSS = (
    f"#{LEGEND_ID}{{position:fixed;left:10px;bottom:10px;z-index:10;max-width:42vw;"
    "background:rgba(255,255,255,0.88);color:#222;border-radius:6px;padding:8px 12px;"
    "font:13px/1.45 system-ui,sans-serif;box-shadow:0 1px 4px rgba(0,0,0,0.3)}"
    f"#{LEGEND_ID} .title{{font-weight:600;margin-bottom:4px}}"
    f"#{LEGEND_ID} ul{{list-style:none;margin:0;padding:0}}"
    f"#{LEGEND_ID} .sw{{display:inline-block;vertical-align:middle;margin-right:8px;"
    "width:16px;height:12px;border-radius:2px}"
    f"#{LEGEND_ID} .sw.line{{height:4px}}"
    f"#{LEGEND_ID} .sw.dot{{width:11px;height:11px;border-radius:50%;margin:0 13px 0 2px}}"
    f"#{LEGEND_ID} .sw.gradient{{width:60px}}"
    f"#{LEGEND_ID} .sw.arrow{{width:auto;height:auto;font-weight:700;font-size:15px}}"
    f"#{LEGEND_ID} .detail{{color:#666}}"
)
