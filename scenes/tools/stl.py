"""Closed triangle meshes of unions of axis-aligned boxes, written as binary STL with numpy.

A solid is a set of boxes to add and boxes to cut out (``solid = ∪ add − ∪ cut``, e.g. a
wall with windows). :func:`box_union_mesh` cuts space into the grid of every box face's
coordinate, keeps the grid cells inside the solid, and emits the faces between a kept cell
and a cell that is not kept: a closed, outward-oriented surface with no inner faces, which
Coal loads as a BVH (meshes are surfaces to Coal: a robot entirely inside a solid does not
collide with it, so keep walls thinner than the robot). :func:`write_stl` writes binary
STL (80-byte header, triangle count, 50 bytes per triangle).
"""

from __future__ import annotations

import struct
from collections.abc import Sequence
from pathlib import Path

import numpy as np

Box = tuple[Sequence[float], Sequence[float]]  # (lower corner, upper corner)


def _inside(points: np.ndarray, boxes: Sequence[Box]) -> np.ndarray:
    inside = np.zeros(len(points), dtype=bool)
    for lo, hi in boxes:
        inside |= np.all((points > np.asarray(lo)) & (points < np.asarray(hi)), axis=1)
    return inside


def box_union_mesh(add: Sequence[Box], cut: Sequence[Box] = ()) -> np.ndarray:
    """Triangles (T, 3 vertices, 3) of the surface of ``∪ add − ∪ cut``, outward normals."""
    boxes = [*add, *cut]
    axes = [np.unique(np.concatenate([[b[0][i], b[1][i]] for b in boxes])) for i in range(3)]
    shape = tuple(len(a) - 1 for a in axes)
    centres = [(a[:-1] + a[1:]) / 2.0 for a in axes]
    grid = np.stack(np.meshgrid(*centres, indexing="ij"), axis=-1).reshape(-1, 3)
    solid = (_inside(grid, add) & ~_inside(grid, cut)).reshape(shape)
    padded = np.pad(solid, 1)
    triangles = []
    for axis in range(3):
        for side in (-1, 1):
            neighbour = np.roll(padded, -side, axis=axis)[1:-1, 1:-1, 1:-1]
            for cell in np.argwhere(solid & ~neighbour):
                triangles += _face(axes, cell, axis, side)
    return np.array(triangles, dtype=float)


def _face(axes, cell: np.ndarray, axis: int, side: int) -> list[np.ndarray]:
    """Two triangles of the face of grid ``cell`` normal to ``axis`` on ``side`` (±1)."""
    u, v = (axis + 1) % 3, (axis + 2) % 3
    level = axes[axis][cell[axis] + (1 if side > 0 else 0)]
    corners = []
    for du, dv in ((0, 0), (1, 0), (1, 1), (0, 1)):
        p = np.empty(3)
        p[axis] = level
        p[u] = axes[u][cell[u] + du]
        p[v] = axes[v][cell[v] + dv]
        corners.append(p)
    a, b, c, d = corners  # counter-clockwise seen from +axis (u, v, axis right-handed)
    if side > 0:
        return [np.array([a, b, c]), np.array([a, c, d])]
    return [np.array([a, c, b]), np.array([a, d, c])]


def write_stl(path: Path, triangles: np.ndarray, name: str = "hpp-irrt") -> None:
    """Write ``triangles`` (T, 3, 3) as a binary STL file."""
    triangles = np.asarray(triangles, dtype=np.float32)
    normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    records = np.zeros(len(triangles), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    records["n"], records["v"] = normals, triangles
    header = name.encode()[:80].ljust(80, b" ")
    Path(path).write_bytes(header + struct.pack("<I", len(triangles)) + records.tobytes())
