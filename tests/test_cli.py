import json

import numpy as np
import pinocchio as pin
import pytest

from hpp_irrt.cli import main
from hpp_irrt.model import make_root_joint
from hpp_irrt.resources import package_dirs


def independent_recheck(record: dict, step: float = 0.001) -> int:
    """Re-check a JSON path with plain Pinocchio from the URDF paths it names."""
    model = pin.buildModelFromUrdf(record["robot_urdf"], make_root_joint(record["root_joint"]))
    dirs = [*package_dirs(), str(__import__("pathlib").Path(record["robot_urdf"]).parent)]
    geom = pin.buildGeomFromUrdf(
        model, record["robot_urdf"], pin.GeometryType.COLLISION, package_dirs=dirs
    )
    n_robot = len(geom.geometryObjects)
    for urdf in record["scene_urdfs"]:
        scene = pin.buildModelFromUrdf(urdf)
        for obj in pin.buildGeomFromUrdf(
            scene, urdf, pin.GeometryType.COLLISION, package_dirs=dirs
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
        n = max(2, int(np.ceil(np.linalg.norm(a[:3] - b[:3]) / step)) + 50)
        for t in np.linspace(0, 1, n):
            # the straight line of hpp-irrt: linear translation, rotation about a fixed axis
            q = (
                pin.interpolate(model, a, b, t)
                if record["root_joint"] == "translation2d"
                else a.copy()
            )
            if record["root_joint"] != "translation2d":
                k = 3 if record["root_joint"] == "freeflyer" else 2
                q[:k] = (1 - t) * a[:k] + t * b[:k]
                if record["root_joint"] == "freeflyer":
                    q[3:] = pin.Quaternion(a[3:]).slerp(t, pin.Quaternion(b[3:])).coeffs()
                else:
                    angle = np.arctan2(a[3], a[2]) + t * np.arctan2(
                        a[2] * b[3] - a[3] * b[2], a[2] * b[2] + a[3] * b[3]
                    )
                    q[2:] = np.cos(angle), np.sin(angle)
            assert not pin.computeCollisions(model, data, geom, gdata, q, True), f"collision at {q}"
            checked += 1
    return checked


@pytest.mark.parametrize("name", ["hole", "apartment"])
def test_plan_writes_json_that_anyone_can_recheck(tmp_path, capsys, name):
    out = tmp_path / "run.json"
    code = main(
        [
            "plan",
            "--problem",
            name,
            "--planner",
            "rrtconnect",
            "--seed",
            "1",
            "--time-limit",
            "30",
            "--json",
            str(out),
        ]
    )
    assert code == 0
    printed = capsys.readouterr().out
    for word in ("solved True", "time", "iterations", "nodes", "collision checks", "path length"):
        assert word in printed
    record = json.loads(out.read_text())
    for key in (
        "solved",
        "time",
        "iterations",
        "nodes",
        "collision_checks",
        "path_length",
        "path",
        "nq",
        "root_joint",
        "robot_urdf",
        "scene_urdfs",
    ):
        assert key in record
    assert record["robot_urdf"].startswith("/") and all(
        u.startswith("/") for u in record["scene_urdfs"]
    )
    assert independent_recheck(record) > 100


def test_plan_html(tmp_path):
    out = tmp_path / "replay.html"
    assert main(["plan", "--problem", "easy", "--time-limit", "10", "--html", str(out)]) == 0
    html = out.read_text()
    assert len(html) > 100_000 and "<html" in html.lower()


def test_time_limit_must_be_positive(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["plan", "--problem", "easy", "--time-limit", "0"])
    assert exc.value.code == 2
    assert "must be > 0" in capsys.readouterr().err


def test_errors_are_reported_not_raised(capsys):
    assert main(["plan", "--problem", "nope"]) == 2
    assert "unknown problem 'nope'" in capsys.readouterr().err
    assert main(["plan", "--problem", "hole", "--param", "hole_size=-1"]) == 2
    assert "hole_size" in capsys.readouterr().err
