"""The README's examples work as written, also when a solve fails."""

import re
from pathlib import Path

import pytest

import hpp_irrt
from hpp_irrt import IterationLimit

README = Path(__file__).resolve().parent.parent / "README.md"


def tour() -> str:
    return re.findall(r"```python\n(.*?)```", README.read_text(), re.S)[0]


def test_readme_starts_with_the_two_commands():
    blocks = re.findall(r"```bash\n(.*?)```", README.read_text(), re.S)
    assert "hpp-irrt interactive --problem silencer --device simulated" in blocks[0]
    assert "--html silencer.html" in blocks[0]
    assert "--record silencer_session.json" in blocks[0]  # the main run is replayable
    assert 'pip install ".[test]" && python -m pytest -q' in blocks[1]


def test_readme_animate_example_uses_a_planar_problem():
    from hpp_irrt import load_problem

    commands = re.findall(r"```sh\n(.*?)```", README.read_text(), re.S)[0]
    animate = re.search(r"hpp-irrt animate --path (\S+)", commands)
    assert animate, commands
    record = animate.group(1)
    plan = re.search(rf"hpp-irrt plan --problem (\S+) .*--json {re.escape(record)}", commands)
    assert plan, f"no `hpp-irrt plan ... --json {record}` before the animate example"
    assert load_problem(plan.group(1)).root_joint in ("planar", "translation2d")


@pytest.mark.timeout(300)
def test_readme_tour_runs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    exec(compile(tour(), str(README), "exec"), {})
    assert (tmp_path / "session.json").is_file()


@pytest.mark.timeout(300)
def test_readme_tour_survives_failed_solves(tmp_path, monkeypatch, capsys):
    """Every solve of the tour gives up at once: the tour goes on and says so."""
    solve, run = hpp_irrt.RRTConnect.solve, hpp_irrt.InteractiveSession.run

    def give_up(self, termination=None, time_limit=None, **kwargs):
        return solve(self, termination=IterationLimit(1), **kwargs)

    def short_session(self, time_limit=None, termination=None, **kwargs):
        return run(self, termination=IterationLimit(32), **kwargs)

    monkeypatch.setattr(hpp_irrt.RRTConnect, "solve", give_up)
    monkeypatch.setattr(hpp_irrt.InteractiveSession, "run", short_session)
    monkeypatch.chdir(tmp_path)
    exec(compile(tour(), str(README), "exec"), {})
    printed = capsys.readouterr().out.split("\n")
    assert printed[0].startswith("False ")  # the first solve failed, and the tour went on
    assert (tmp_path / "session.json").is_file()
