"""The command line's shared pieces: the live progress line, quiet off a terminal."""

from __future__ import annotations

import io
import sys
import time
from types import SimpleNamespace

import pytest

from hpp_irrt.cli.common import Progress


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


@pytest.mark.parametrize(("stream", "enabled", "shown"), [
    (Terminal, True, True), (Terminal, False, False), (io.StringIO, True, False),
])  # fmt: skip
def test_progress_line_only_on_a_terminal_and_not_quiet(monkeypatch, stream, enabled, shown):
    err = stream()
    monkeypatch.setattr(sys, "stderr", err)
    planner = SimpleNamespace(stats=SimpleNamespace(iterations=0, nodes=1, termination=""))
    with Progress(lambda: planner, time_limit=10.0, enabled=enabled, period=0.01):
        for i in range(1, 30):
            planner.stats.iterations, planner.stats.nodes = 10 * i, i
            time.sleep(0.01)
        planner.stats.termination = "solved"  # then the path is shortened
        time.sleep(0.1)
    text = err.getvalue()
    assert ("iterations" in text and "nodes" in text and "/10 s" in text) is shown
    assert ("(solved; shortening the path" in text) is shown
    if shown:
        last = text.rsplit("iterations ", 1)[1].split()
        assert int(last[0]) > 10 and last[1] == "nodes"
