"""Reading back a standalone meshcat page: the scene commands it replays, decoded."""

from __future__ import annotations

import base64
import re

import numpy as np
import pinocchio as pin
import pytest
import umsgpack

# msgpack-lite's typed-array extension codes, as meshcat's viewer decodes them
_TYPED = {0x12: np.uint8, 0x14: np.uint16, 0x15: np.int32, 0x16: np.uint32, 0x17: np.float32}


def _typed(value):
    if isinstance(value, umsgpack.Ext):
        return np.frombuffer(value.data, dtype=_TYPED[value.type])
    if isinstance(value, dict):
        return {k: _typed(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_typed(v) for v in value]
    return value


def decode_page(html: str) -> list[dict]:
    """The commands of a page made by ``Visualizer.static_html()``, in page order, with
    typed arrays as numpy arrays and, under ``"page_bytes"``, the characters each takes."""
    blobs = re.findall(r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"\)', html)
    commands = [_typed(umsgpack.unpackb(base64.b64decode(b))) for b in blobs]
    for command, blob in zip(commands, blobs, strict=True):
        command["page_bytes"] = len(blob)
    return commands


@pytest.fixture
def page_commands():
    return decode_page


def played(name: str, frames: np.ndarray, values: np.ndarray, frame: float) -> np.ndarray:
    """What three.js shows of a decoded track at ``frame``: the position (3,) by linear
    interpolation, or the rotation matrix by slerp (Pinocchio's, independent of the module
    under test) between the bracketing keys."""
    values = np.asarray(values, dtype=float).reshape(len(frames), -1)
    i = int(np.clip(np.searchsorted(frames, frame, side="right") - 1, 0, len(frames) - 2))
    u = float(np.clip((frame - frames[i]) / (frames[i + 1] - frames[i]), 0.0, 1.0))
    a, b = values[i], values[i + 1]
    if name == ".position":
        return (1 - u) * a + u * b
    qa, qb = pin.Quaternion(a[3], *a[:3]), pin.Quaternion(b[3], *b[:3])
    return qa.slerp(u, qb).toRotationMatrix()


def animation_of(commands: list[dict]) -> dict[str, dict[str, tuple[np.ndarray, np.ndarray]]]:
    """The page's animation: node path -> track name -> (frames, values)."""
    (command,) = [c for c in commands if c["type"] == "set_animation"]
    return {
        a["path"]: {t["name"]: (t["times"], t["values"]) for t in a["clip"]["tracks"]}
        for a in command["animations"]
    }


def replay_error(
    tracks: dict, frame: int, placement: pin.SE3, static: pin.SE3, points: np.ndarray
) -> float:
    """Largest distance between ``points`` (in the node's frame) placed by ``placement`` and
    placed by the ``tracks`` at ``frame`` (by the ``static`` pose where a track is absent)."""
    p = played(".position", *tracks[".position"], frame) if ".position" in tracks else None
    R = played(".quaternion", *tracks[".quaternion"], frame) if ".quaternion" in tracks else None
    p = static.translation if p is None else p
    R = static.rotation if R is None else R
    true = points @ placement.rotation.T + placement.translation
    return float(np.max(np.linalg.norm(true - (points @ R.T + p), axis=1)))


@pytest.fixture
def player():
    return played


@pytest.fixture
def page_animation():
    return animation_of


@pytest.fixture
def replay_distance():
    return replay_error
