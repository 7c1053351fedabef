"""Helpers of the command-line tests: run ``hpp-irrt`` in-process, re-check a run record
independently of hpp-irrt (plain Pinocchio, the local path the record names)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from hpp_irrt.cli import main
from hpp_irrt.model import make_root_joint
from hpp_irrt.resources import package_dirs


def run_cli(capsys, *argv: str) -> tuple[int, str, str]:
    """``hpp-irrt ARGV`` in this process: (exit code, stdout, stderr)."""
    code = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def geodesic(a: np.ndarray, b: np.ndarray, t: float, root_joint: str) -> np.ndarray:
    """The local path a record names: straight translation, constant-rate rotation about a
    fixed axis (R³ × SO(3), R² × SO(2)) — written here without hpp-irrt."""
    if root_joint == "translation2d":
        return (1 - t) * a + t * b
    k = 3 if root_joint == "freeflyer" else 2
    q = a.copy()
    q[:k] = (1 - t) * a[:k] + t * b[:k]
    if root_joint == "freeflyer":
        q[3:] = pin.Quaternion(a[3:]).slerp(t, pin.Quaternion(b[3:])).coeffs()
    else:
        turn = np.arctan2(a[2] * b[3] - a[3] * b[2], a[2] * b[2] + a[3] * b[3])
        angle = np.arctan2(a[3], a[2]) + t * turn
        q[2:] = np.cos(angle), np.sin(angle)
    return q


def independent_recheck(record: dict, step: float = 0.002) -> int:
    """Re-check a JSON run record's path with plain Pinocchio from the URDFs it names;
    returns the number of configurations checked."""
    assert record["local_path"]["space"] in ("R3 x SO(3)", "R2 x SO(2)", "R2")
    urdf = record["robot_urdf"]
    model = pin.buildModelFromUrdf(urdf, make_root_joint(record["root_joint"]))
    dirs = [*package_dirs(), str(Path(urdf).parent)]
    geom = pin.buildGeomFromUrdf(model, urdf, pin.GeometryType.COLLISION, package_dirs=dirs)
    n_robot = len(geom.geometryObjects)
    for scene_urdf in record["scene_urdfs"]:
        scene = pin.buildModelFromUrdf(scene_urdf)
        for obj in pin.buildGeomFromUrdf(
            scene, scene_urdf, pin.GeometryType.COLLISION, package_dirs=dirs
        ).geometryObjects:
            geom.addGeometryObject(obj)
    for r in range(n_robot):
        for o in range(n_robot, len(geom.geometryObjects)):
            geom.addCollisionPair(pin.CollisionPair(r, o))
    data, gdata = model.createData(), geom.createData()
    path = np.array(record["path"])
    assert path.shape[1] == record["nq"] == model.nq
    checked = 0
    for a, b in zip(path[:-1], path[1:], strict=True):
        k = 2 if record["root_joint"] != "freeflyer" else 3
        n = max(2, int(np.ceil(np.linalg.norm(a[:k] - b[:k]) / step)) + 50)
        for t in np.linspace(0, 1, n):
            q = geodesic(a, b, t, record["root_joint"])
            assert not pin.computeCollisions(model, data, geom, gdata, q, True), f"collides at {q}"
            checked += 1
    return checked


@pytest.fixture(scope="session")
def session_files(tmp_path_factory) -> dict[str, Path]:
    """One ``hpp-irrt interactive`` run on ``easy`` (simulated user): its ``--record`` and
    ``--json`` files, and the exit code."""
    folder = tmp_path_factory.mktemp("session")
    files = {"record": folder / "session.json", "json": folder / "run.json"}
    code = main(
        [
            "interactive",
            "--problem",
            "easy",
            "--dexterity",
            "expert",
            "--time-limit",
            "30",
            "--record",
            str(files["record"]),
            "--json",
            str(files["json"]),
        ]
    )
    assert code == 0
    return files
