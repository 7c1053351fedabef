"""The README's examples work as written."""

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parent.parent / "README.md"


def test_readme_starts_with_the_two_commands():
    blocks = re.findall(r"```bash\n(.*?)```", README.read_text(), re.S)
    assert "hpp-irrt interactive --problem silencer --device simulated" in blocks[0]
    assert "--html silencer.html" in blocks[0]
    assert 'pip install ".[test]" && python -m pytest -q' in blocks[1]


@pytest.mark.timeout(300)
def test_readme_tour_runs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)[0]
    exec(compile(code, str(README), "exec"), {})
    assert (tmp_path / "session.json").is_file()
