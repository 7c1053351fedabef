"""robots/ and scenes/ must be found after a normal, non-editable install too."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.timeout(300)
def test_non_editable_install_finds_robots_and_scenes(tmp_path):
    wheel_dir, target, source = tmp_path / "wheel", tmp_path / "site", tmp_path / "src"
    ignore = shutil.ignore_patterns(
        ".git", ".ci-venv", ".ci-cache", "build", "*.egg-info", "__pycache__", ".*cache"
    )
    shutil.copytree(ROOT, source, ignore=ignore)  # a clean tree: no stale build/ of the checkout
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(wheel_dir),
            str(source),
        ],
        check=True,
    )
    wheel = next(wheel_dir.glob("hpp_irrt-*.whl"))
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "--no-deps",
            "-q",
            "--target",
            str(target),
            str(wheel),
        ],
        check=True,
    )
    script = (
        "import hpp_irrt, hpp_irrt.resources as r\n"
        f"assert r.robots_dir().is_relative_to(r'{target}'), r.robots_dir()\n"
        "assert (r.robots_dir() / 'silencer' / 'meshes' / 'silencer.stl').is_file()\n"
        "p = hpp_irrt.load_problem('silencer'); print(p.name, len(p.scene.collision_objects))\n"
        "p = hpp_irrt.load_problem('hole', {'hole_size': 0.3}); print(p.name)\n"
    )
    env = {**os.environ, "PYTHONPATH": str(target)}
    result = subprocess.run(
        [sys.executable, "-c", script], cwd=tmp_path, env=env, capture_output=True, text=True
    )
    assert result.returncode == 0, result.stderr
    assert "silencer" in result.stdout and "hole" in result.stdout
