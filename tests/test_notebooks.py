"""Every notebook runs top to bottom (simulated user, no device, no display)."""

from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

#: what each notebook must print (beyond running without error)
EXPECTED = {
    "01_silencer_disassembly": ("solved True", "collisions: 0", "same tree: True"),
    "02_character_locomotion": ("solved True", "s of walking", "kB"),
    "03_interactive_locomotion": ("m walked", "collisions: 0", "kB"),
}

NOTEBOOKS = sorted((Path(__file__).resolve().parent.parent / "notebooks").glob("*.ipynb"))


@pytest.mark.timeout(600)
@pytest.mark.parametrize("notebook", NOTEBOOKS, ids=[n.stem for n in NOTEBOOKS])
def test_notebook_executes(notebook, tmp_path):
    nb = nbformat.read(notebook, as_version=4)
    NotebookClient(
        nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}
    ).execute()
    outputs = [o for cell in nb.cells if cell.cell_type == "code" for o in cell.get("outputs", [])]
    assert not [o for o in outputs if o.get("output_type") == "error"]
    text = "".join(o.get("text", "") for o in outputs)
    for expected in EXPECTED.get(notebook.stem, ()):
        assert expected in text, f"{notebook.name}: no {expected!r} in its outputs"


def test_there_are_notebooks():
    assert NOTEBOOKS
