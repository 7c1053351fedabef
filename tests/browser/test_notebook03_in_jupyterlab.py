"""Notebook 03 in a real JupyterLab (default settings) in headless Chromium: a person moves
the target with the arrow keys and the character walks after it.

The test opens a copy of notebook 03 switched to the keyboard device (and a longer
session), runs its cells up to the session's start, holds arrow keys on the widget, and
asks the kernel (a second client) where the character's root went; a screenshot of the
notebook is kept. Needs Debian's ``chromium`` and the test extra (``playwright``,
``jupyterlab``).
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from .jupyterlab import CHROMIUM, Jupyter, cell_index, chromium_page, open_notebook, run_code_cells

NOTEBOOK = Path(__file__).resolve().parents[2] / "notebooks" / "03_interactive_locomotion.ipynb"

pytestmark = [
    pytest.mark.skipif(
        not CHROMIUM.exists(), reason="needs /usr/bin/chromium (Debian package chromium)"
    ),
    pytest.mark.timeout(900),
]


def keyboard_copy(directory: Path) -> Path:
    """Notebook 03 with the keyboard device and a session long enough to steer."""
    import nbformat

    notebook = nbformat.read(NOTEBOOK, as_version=4)
    (choice,) = [c for c in notebook.cells if c.source.startswith('DEVICE = "simulated"')]
    choice.source = choice.source.replace('"simulated"', '"keyboard"', 1)
    (start,) = [c for c in notebook.cells if "session.start(duration=" in c.source]
    start.source = start.source.replace("duration=12.0", "duration=300.0")
    nbformat.write(notebook, directory / NOTEBOOK.name)
    return directory / NOTEBOOK.name


@pytest.fixture
def jupyter(tmp_path):
    keyboard_copy(tmp_path)
    server = Jupyter(tmp_path)
    yield server
    server.close()


def test_the_arrow_keys_move_the_character_in_jupyterlab(jupyter, tmp_path):
    with chromium_page() as page:
        open_notebook(page, jupyter, NOTEBOOK)
        run_code_cells(page, 0, cell_index("session.start(", NOTEBOOK), NOTEBOOK)
        kernel = jupyter.kernel()
        try:
            assert kernel.value("type(device).__name__") == "NotebookDevice"
            assert kernel.value("session.running"), "the start cell should return, running"
            widget = page.locator(".hpp-irrt-joystick").first
            widget.locator(".hpp-irrt-help").click()  # focus the widget

            def root() -> list[float]:
                return kernel.value("session.root[-1].tolist() if session.blocks else None")

            def standing() -> list[float]:
                """The root once the character stands still again."""
                deadline, q = time.monotonic() + 60, root()
                while time.monotonic() < deadline:
                    time.sleep(1.0)
                    q, before = root(), q
                    if q is not None and q == before and kernel.value("session._standing()"):
                        return q
                raise AssertionError(
                    f"the character never stopped: {kernel.value('session.status()')}"
                )

            def hold(key: str, seconds: float) -> None:
                page.keyboard.down(key)
                time.sleep(seconds)
                page.keyboard.up(key)

            deadline = time.monotonic() + 60
            while root() is None and time.monotonic() < deadline:
                time.sleep(0.3)
            r0 = standing()
            hold("ArrowRight", 1.5)  # the target goes east along the corridor of bedroom 1
            r1 = standing()
            hold("ArrowLeft", 1.0)  # then back west (north and south are the bed, the wardrobe)
            r2 = standing()
            page.screenshot(path=str(tmp_path / "notebook03.png"), full_page=True)
            status = kernel.value("session.status()")
            events = kernel.value("[e.kind for e in session.events]")
        finally:
            kernel.run("session.stop(); session.wait(); view.close()", timeout=120)
            kernel.run("import hpp_irrt.viewer; hpp_irrt.viewer.close_server()")
            kernel.client.stop_channels()
    dx, dy = r1[0] - r0[0], r1[1] - r0[1]
    assert dx > 0.5 and abs(dy) < 0.2, (r0, r1, status, events)  # east
    ex, ey = r2[0] - r1[0], r2[1] - r1[1]
    assert ex < -0.3 and abs(ey) < 0.2, (r1, r2, status, events)  # west
    assert (tmp_path / "notebook03.png").stat().st_size > 10_000
