"""Compact meshcat animations: keyframes the eye cannot see are dropped, the rest packed.

``meshcat.animation.Animation`` keys every node at every frame, each key a msgpack map
``{"time", "value"}`` of float64 (~60 bytes of page per key, base64 included): a 20 s walk
of the 23 meshes of the ``human`` model at 30 fps is 1.9 MB. :class:`CompactAnimation` is
a drop-in for ``Visualizer.set_animation`` (it has the same ``lower()``) that

* keeps, per node and per track (position, orientation), only the frames needed for the
  player's interpolation — linear for positions, slerp for orientations, as three.js does —
  to reproduce every original frame within ``tolerance``: the bound is on the displacement
  of every vertex of the node's mesh, ``|Δp| + |Δθ|·radius <= tolerance`` with ``radius``
  the distance of the mesh's farthest vertex from the node's origin (half of the tolerance
  for each term);
* leaves out the tracks that do not move (within the same bound): the node's static
  transform, sent before the animation, already places it; a node that does not move at
  all is not in the animation;
* sends each track as three.js's flat ``times`` / ``values`` arrays (Float32Array, the
  typed-array extension of meshcat's msgpack) instead of a list of maps.

Rotations are handled by :mod:`scipy.spatial.transform` (``Rotation``, ``Slerp``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import umsgpack
from scipy.spatial.transform import Rotation, Slerp

#: msgpack extension code of a Float32Array in meshcat's viewer (msgpack-lite's codes).
_FLOAT32_EXT = 0x17


@dataclass(frozen=True)
class Track:
    """Keys of one property of one node: ``frames`` (K,) and ``values`` (K, 3) positions or
    (K, 4) quaternions ``(x, y, z, w)`` (three.js's order)."""

    name: str  # "position" or "quaternion"
    frames: np.ndarray
    values: np.ndarray

    def lower(self) -> dict:
        jstype = "vector3" if self.name == "position" else "quaternion"
        return {
            "name": "." + self.name,
            "type": jstype,
            "times": umsgpack.Ext(_FLOAT32_EXT, self.frames.astype(np.float32).tobytes()),
            "values": umsgpack.Ext(_FLOAT32_EXT, self.values.astype(np.float32).tobytes()),
        }


class CompactAnimation:
    """A meshcat animation with decimated, packed keyframes (see the module docstring).

    Args:
        fps: frame rate of the frames given to :meth:`add_node` (frames per second).
        tolerance: the largest displacement of a mesh vertex from where the full animation
            puts it, at any original frame (scene units).
    """

    def __init__(self, fps: float, tolerance: float) -> None:
        if not fps > 0 or not np.isfinite(fps):
            raise ValueError(f"animation frame rate must be > 0, got {fps}")
        if not tolerance >= 0:
            raise ValueError(f"keyframe tolerance must be >= 0, got {tolerance}")
        self.fps, self.tolerance = float(fps), float(tolerance)
        self.frames = 0
        self.tracks: dict[str, list[Track]] = {}  # node path -> its moving tracks
        self.original_keys = 0  # keys meshcat's Animation would have sent

    def add_node(
        self, path: str, positions: np.ndarray, rotations: np.ndarray, radius: float
    ) -> None:
        """Key the node at meshcat ``path`` (e.g. ``/meshcat/robot/link``, as
        ``Visualizer[...].path.lower()`` gives) through ``positions`` (F, 3) and
        rotation matrices ``rotations`` (F, 3, 3), one per frame; ``radius`` bounds the
        distance of the node mesh's vertices from its origin."""
        positions = np.asarray(positions, dtype=float)
        rotations = Rotation.from_matrix(np.asarray(rotations, dtype=float))
        frames = len(positions)
        if frames < 2 or len(rotations) != frames:
            raise ValueError(f"{path}: need >= 2 frames of positions and rotations alike")
        if self.frames and frames != self.frames:
            raise ValueError(f"{path}: {frames} frames, the animation has {self.frames}")
        self.frames = frames
        self.original_keys += 2 * frames
        half = 0.5 * self.tolerance
        quats = rotations.as_quat()  # x, y, z, w
        tracks = []
        keep = _decimate(
            lambda k: _position_error(positions, k),
            np.linalg.norm(positions - positions[0], axis=1),
            half,
        )
        if keep is not None:
            tracks.append(Track("position", np.flatnonzero(keep), positions[keep]))
        radius = max(float(radius), 1e-12)
        keep = _decimate(
            lambda k: radius * _angle_error(rotations, k),
            radius * (rotations[0].inv() * rotations).magnitude(),
            half,
        )
        if keep is not None:
            tracks.append(Track("quaternion", np.flatnonzero(keep), quats[keep]))
        if tracks:
            self.tracks[path] = tracks
        else:
            self.tracks.pop(path, None)

    @property
    def keys(self) -> int:
        """Keys sent (all tracks of all nodes)."""
        return sum(len(t.frames) for tracks in self.tracks.values() for t in tracks)

    def lower(self) -> list[dict]:
        """meshcat's ``set_animation`` payload (one clip per moving node)."""
        return [
            {
                "path": path,
                "clip": {
                    "fps": self.fps,
                    "name": "default",
                    "tracks": [t.lower() for t in tracks],
                },
            }
            for path, tracks in self.tracks.items()
        ]


def sample(track: Track, frames: np.ndarray) -> np.ndarray:
    """What the player shows of ``track`` at (fractional) ``frames``: linear interpolation
    of positions, slerp of quaternions between the kept keys."""
    frames = np.clip(np.asarray(frames, dtype=float), track.frames[0], track.frames[-1])
    if track.name == "position":
        return np.column_stack(
            [np.interp(frames, track.frames, track.values[:, i]) for i in range(3)]
        )
    return Slerp(track.frames, Rotation.from_quat(track.values))(frames).as_quat()


def _position_error(positions: np.ndarray, keep: np.ndarray) -> np.ndarray:
    t = np.arange(len(positions), dtype=float)
    k = np.flatnonzero(keep)
    approx = np.column_stack([np.interp(t, k, positions[k, i]) for i in range(3)])
    return np.linalg.norm(approx - positions, axis=1)


def _angle_error(rotations: Rotation, keep: np.ndarray) -> np.ndarray:
    t = np.arange(len(rotations), dtype=float)
    k = np.flatnonzero(keep)
    approx = Slerp(k, rotations[k])(t)
    return (approx.inv() * rotations).magnitude()


def _decimate(error, static_error: np.ndarray, tolerance: float) -> np.ndarray | None:
    """The fewest-ish frames (a boolean mask) whose interpolation stays within
    ``tolerance`` of every frame (``error(mask)`` gives the error at every frame), or None
    when the value never moves from its first frame by more than ``tolerance``
    (``static_error``: the distance of every frame from the first).

    Starts from the two end frames and, while some frame is off, adds the worst frame of
    every segment that has one (Douglas-Peucker, all segments of a round at once)."""
    if float(np.max(static_error)) <= tolerance:
        return None  # static: the node's static transform already shows it
    keep = np.zeros(len(static_error), dtype=bool)
    keep[[0, -1]] = True
    while True:
        err = error(keep)
        bad = err > tolerance
        if not bad.any():
            return keep
        segment = np.cumsum(keep) - 1  # index of the kept frame each frame follows
        order = np.lexsort((-err, segment))
        first = np.r_[True, segment[order][1:] != segment[order][:-1]]
        worst = order[first]
        keep[worst[bad[worst]]] = True
