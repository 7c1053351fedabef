"""A Pinocchio model in meshcat, compact: indexed meshes and decimated keyframes.

Pinocchio's ``MeshcatVisualizer`` embeds each STL / OBJ mesh file as it is: a binary STL
repeats every vertex of every triangle (50 bytes a triangle), so the 23 meshes of the
``human`` model weigh 7.3 MB in a standalone page. :class:`ModelVisualizer` sends instead
the triangles Pinocchio already loaded into the geometry object (a Coal ``BVHModel`` with
shared vertices) as a ``BufferGeometry`` with a ``Uint16`` index (``Uint32`` beyond 65 535
vertices): ~18 bytes a triangle, the same surface; meshcat computes the vertex normals.
Collada files (materials, textures) and primitives are loaded as Pinocchio does.

It also keys its geometries along a sequence of configurations into a
:class:`~.keyframes.CompactAnimation` (:meth:`ModelVisualizer.animation`), the error
bound of each node scaled by the size of its mesh (:attr:`ModelVisualizer.radius`).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Iterable
from pathlib import Path

import coal
import meshcat.geometry as mg
import numpy as np
import pinocchio as pin
import umsgpack
from pinocchio.visualize import MeshcatVisualizer

from .colors import css, hex_int
from .keyframes import CompactAnimation

_UINT16_EXT = 0x14  # msgpack-lite's Uint16Array
_COMPACT_FORMATS = (".stl", ".obj")


def mesh_arrays(obj: pin.GeometryObject) -> tuple[np.ndarray, np.ndarray] | None:
    """Vertices (N, 3) in the mesh file's units (before ``meshScale``) and triangles
    (M, 3) of a geometry object loaded from an STL / OBJ file, or None."""
    geometry = obj.geometry
    if Path(obj.meshPath).suffix.lower() not in _COMPACT_FORMATS or not isinstance(
        geometry, coal.BVHModelBase
    ):
        return None
    scale = np.asarray(obj.meshScale, dtype=float)
    if geometry.num_tris == 0 or np.any(scale == 0):
        return None
    vertices = np.asarray(geometry.vertices(), dtype=float) / scale  # Coal applied the scale
    # Coal's Python API gives one triangle per call: ~1.5 µs each, 0.15 s for the human model
    triangles = np.array(
        [(t[0], t[1], t[2]) for t in map(geometry.tri_indices, range(geometry.num_tris))],
        dtype=np.int64,
    )
    return vertices, triangles


class IndexedMeshGeometry(mg.TriangularMeshGeometry):
    """meshcat's ``TriangularMeshGeometry`` with a 16-bit index when the vertices allow."""

    def lower(self, object_data):
        data = super().lower(object_data)
        if len(self.vertices) <= np.iinfo(np.uint16).max:
            index = np.ascontiguousarray(self.faces, dtype=np.uint16)
            data["data"]["index"] = {
                "itemSize": 1,
                "type": "Uint16Array",
                "array": umsgpack.Ext(_UINT16_EXT, index.tobytes()),
                "normalized": False,
            }
        return data


def set_colors(
    geom: pin.GeometryModel,
    rgba: Callable[[np.ndarray], tuple[float, ...]],
    ids: Iterable[int] | None = None,
    override_materials: bool = False,
) -> None:
    """Replace the colour of geometry objects ``ids`` (default all) by ``rgba(old colour)``;
    collada meshes keep their own materials (colours, textures) unless
    ``override_materials``."""
    for i in range(len(geom.geometryObjects)) if ids is None else ids:
        obj = geom.geometryObjects[i]
        obj.meshColor = np.asarray(rgba(np.asarray(obj.meshColor, dtype=float)), dtype=float)
        if override_materials:
            obj.overrideMaterial = True


def main_color(objects: Iterable[pin.GeometryObject]) -> str:
    """CSS colour of most of the geometry ``objects`` (grey when there is none)."""
    colors = [css(o.meshColor) for o in objects]
    return Counter(colors).most_common(1)[0][0] if colors else "#999999"


class ModelVisualizer(MeshcatVisualizer):
    """Pinocchio's meshcat visualizer, compact (see the module docstring).

    ``radius[node]``: for each loaded geometry, the distance of its farthest vertex (the
    farthest corner of its bounding box, for primitives) from its origin, scale applied.
    """

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.radius: dict[str, float] = {}

    def loadViewerGeometryObject(self, geometry_object, geometry_type, color=None):  # noqa: N802
        node = self.getViewerNodeName(geometry_object, geometry_type)
        arrays = mesh_arrays(geometry_object)
        self.radius[node] = _radius(geometry_object, arrays)
        if arrays is None:
            return super().loadViewerGeometryObject(geometry_object, geometry_type, color)
        rgba = np.asarray(geometry_object.meshColor if color is None else color, dtype=float)
        material = mg.MeshPhongMaterial(color=hex_int(rgba))
        if rgba[3] < 1.0:
            material.transparent, material.opacity = True, float(rgba[3])
        self.viewer[node].set_object(IndexedMeshGeometry(*arrays), material)
        return None

    def node(self, obj: pin.GeometryObject) -> str:
        """meshcat node of a visual geometry object."""
        return self.getViewerNodeName(obj, pin.GeometryType.VISUAL)

    def animation(
        self,
        configurations: np.ndarray,
        fps: float,
        tolerance: float,
        objects: Iterable[pin.GeometryObject] | None = None,
    ) -> CompactAnimation:
        """Key the visual ``objects`` (default all) through ``configurations`` (F, nq) at
        ``fps``; no vertex strays more than ``tolerance`` from the full animation."""
        objects = list(self.visual_model.geometryObjects if objects is None else objects)
        ids = [self.visual_model.getGeometryId(o.name) for o in objects]
        Q = np.atleast_2d(np.asarray(configurations, dtype=float))
        positions = np.empty((len(Q), len(ids), 3))
        rotations = np.empty((len(Q), len(ids), 3, 3))
        for k, q in enumerate(Q):
            pin.forwardKinematics(self.model, self.data, q)
            pin.updateGeometryPlacements(self.model, self.data, self.visual_model, self.visual_data)
            for j, gid in enumerate(ids):
                placement = self.visual_data.oMg[gid]
                positions[k, j], rotations[k, j] = placement.translation, placement.rotation
        animation = CompactAnimation(fps, tolerance)
        for j, obj in enumerate(objects):
            node = self.node(obj)
            path = self.viewer[node].path.lower()
            animation.add_node(path, positions[:, j], rotations[:, j], self.radius.get(node, 0.0))
        return animation


def _radius(obj: pin.GeometryObject, arrays: tuple[np.ndarray, np.ndarray] | None) -> float:
    scale = np.asarray(obj.meshScale, dtype=float)
    if arrays is not None:
        return float(np.max(np.linalg.norm(arrays[0] * scale, axis=1)))
    geometry = obj.geometry
    geometry.computeLocalAABB()
    box = geometry.aabb_local
    corners = np.abs(np.vstack([np.asarray(box.min_), np.asarray(box.max_)]))
    return float(np.linalg.norm(corners.max(axis=0) * scale))
