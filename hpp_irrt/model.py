"""Robot and scene models: URDF files turned into Pinocchio models and Coal geometries.

A *robot* is a URDF whose root link is attached to the world by a chosen root joint:

====================  ==========================  ====  ====
root joint            configuration               nq    nv
====================  ==========================  ====  ====
``freeflyer``         x y z qx qy qz qw  (SE(3))  7     6
``planar``            x y cos θ sin θ    (SE(2))  4     3
``translation2d``     x y                (R²)     2     2
====================  ==========================  ====  ====

A *scene* is a list of URDFs of fixed links (the HPP way to describe obstacles); their
collision geometries are attached to the universe joint of the robot's geometry model, so
that one :func:`pinocchio.computeCollisions` call checks the robot against everything.

Bad files fail early with a :class:`~hpp_irrt.errors.ModelError` naming the file, the link
and the value: malformed XML (with line and column), a mesh that does not exist or that Coal
cannot read (an unsupported format, an empty or corrupt file), an unknown root-joint type.
The files a model was built from (the URDF and its meshes) are kept, so that a record can
fingerprint their content.

URDFs are parsed with the standard library's XML parser rather than ``yourdfpy``: it gives
the line and column of a syntax error, and ``yourdfpy`` accepts (and validates as correct)
meshes that Coal then cannot read.
"""

from __future__ import annotations

import logging
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

from .errors import ModelError
from .resources import package_dirs as default_package_dirs

log = logging.getLogger(__name__)

ROOT_JOINTS = ("freeflyer", "planar", "translation2d")


def make_root_joint(kind: str) -> pin.JointModel:
    """The Pinocchio joint model of a root-joint type (see the module docstring)."""
    if kind == "freeflyer":
        return pin.JointModelFreeFlyer()
    if kind == "planar":
        return pin.JointModelPlanar()
    if kind == "translation2d":
        joint = pin.JointModelComposite(2)
        joint.addJoint(pin.JointModelPX())
        joint.addJoint(pin.JointModelPY())
        return joint
    raise ModelError(f"unknown root joint type {kind!r}; known types: {', '.join(ROOT_JOINTS)}")


def resolve_uri(uri: str, base_dir: Path, package_dirs: list[str]) -> Path | None:
    """Resolve a URDF file reference (``package://``, ``file://``, relative or absolute).

    Returns ``None`` when no candidate exists.
    """
    if uri.startswith("package://"):
        rest = uri[len("package://") :]
        for root in package_dirs:
            candidate = Path(root) / rest
            if candidate.exists():
                return candidate
        return None
    if uri.startswith("file://"):
        uri = uri[len("file://") :]
    candidate = Path(uri)
    if not candidate.is_absolute():
        candidate = base_dir / candidate
    return candidate if candidate.exists() else None


def check_urdf(urdf: Path, package_dirs: list[str]) -> ET.Element:
    """Parse ``urdf`` and check that every mesh it references exists and can be read.

    Raises :class:`ModelError` naming the file (and line/column, or link and mesh).
    """
    return _check_urdf(urdf, package_dirs)[0]


def _check_urdf(urdf: Path, package_dirs: list[str]) -> tuple[ET.Element, list[Path]]:
    """:func:`check_urdf`, also returning the resolved mesh files (each once, in order)."""
    if not urdf.is_file():
        raise ModelError(f"{urdf}: no such URDF file")
    try:
        root = ET.parse(urdf).getroot()
    except ET.ParseError as exc:
        line, column = exc.position
        raise ModelError(
            f"{urdf}: malformed URDF (XML error at line {line}, column {column}): {exc}"
        ) from exc
    if root.tag != "robot":
        raise ModelError(f"{urdf}: malformed URDF: root element is <{root.tag}>, expected <robot>")
    if root.find("link") is None:
        raise ModelError(f"{urdf}: malformed URDF: no <link> element")
    links = {link.get("name") for link in root.iter("link")}
    meshes: list[Path] = []
    for joint in root.iter("joint"):
        for end in ("parent", "child"):
            tag = joint.find(end)
            name = None if tag is None else tag.get("link")
            if name not in links:
                raise ModelError(
                    f"{urdf}: malformed URDF: joint {joint.get('name')!r} has {end} link {name!r}, "
                    f"which is not a <link> of the file"
                )
    for link in root.iter("link"):
        for kind in ("collision", "visual"):
            for element in link.iter(kind):
                _check_geometry(urdf, link.get("name"), kind, element)
                mesh = element.find("geometry/mesh")
                if mesh is None:
                    continue
                filename = mesh.get("filename", "")
                where = f"{urdf}: link {link.get('name')!r} ({kind})"
                found = resolve_uri(filename, urdf.parent, package_dirs)
                if found is None:
                    raise ModelError(
                        f"{where}: mesh file {filename!r} not found (searched relative to "
                        f"{urdf.parent} and in package dirs {package_dirs})"
                    )
                found = found.resolve()
                if found not in meshes:
                    check_mesh(found, where)
                    meshes.append(found)
    return root, meshes


#: Common mesh formats Coal reads through Assimp (which reads others too), for messages.
MESH_FORMATS = ("STL", "OBJ", "DAE", "PLY", "OFF", "glTF", "GLB", "3DS", "FBX")


def _assimp_reason(dump: str) -> str:
    """The reason in Coal's C++ error dump: the lines between ``message:`` and ``Hint:``."""
    lines = [line.strip() for line in dump.splitlines()]
    starts = [i for i, line in enumerate(lines) if line.startswith("message:")]
    body = lines[starts[0] + 1 :] if starts else lines  # after "Could not load resource X"
    reason = " ".join(line for line in body if line and not line.startswith("Hint:"))
    return reason or "unreadable"


def check_mesh(path: Path, where: str) -> None:
    """Refuse a mesh Coal cannot read, with a message naming the file and the formats.

    Coal's own error is a C++ dump ending in "the mesh directory may be wrong", even when
    the file exists but its format is unknown or its content broken.
    """
    formats = ", ".join(MESH_FORMATS)
    if not path.is_file():
        raise ModelError(f"{where}: mesh {path} is not a file")
    try:
        coal.MeshLoader().load(str(path), np.ones(3))
    except (ValueError, RuntimeError) as exc:
        reason = _assimp_reason(str(exc))
        if "no suitable reader" in reason.lower():
            raise ModelError(
                f"{where}: mesh {path}: unsupported mesh format "
                f"{path.suffix or '(no extension)'!r}; supported formats: {formats} "
                "(and the other formats of Assimp)"
            ) from None
        raise ModelError(
            f"{where}: mesh {path} is not a readable {path.suffix.lstrip('.').upper()} "
            f"file: {reason}"
        ) from None


_PRIMITIVES = {"box": {"size": 3}, "cylinder": {"radius": 1, "length": 1}, "sphere": {"radius": 1}}


def _check_geometry(urdf: Path, link: str | None, kind: str, element: ET.Element) -> None:
    """Refuse geometry that urdfdom would silently drop (Pinocchio then loads nothing)."""
    geometry = element.find("geometry")
    shapes = [] if geometry is None else list(geometry)
    where = f"{urdf}: link {link!r} ({kind})"
    if len(shapes) != 1:
        raise ModelError(f"{where}: <geometry> must hold exactly one shape, found {len(shapes)}")
    shape = shapes[0]
    if shape.tag == "mesh":
        if not shape.get("filename"):
            raise ModelError(f"{where}: <mesh> without a filename")
        return
    if shape.tag not in _PRIMITIVES:
        raise ModelError(
            f"{where}: unknown geometry <{shape.tag}>; expected box, cylinder, sphere or mesh"
        )
    for attribute, count in _PRIMITIVES[shape.tag].items():
        text = shape.get(attribute)
        try:
            values = [float(v) for v in (text or "").split()]
        except ValueError:
            values = []
        if len(values) != count or not all(np.isfinite(v) and v > 0 for v in values):
            raise ModelError(
                f"{where}: <{shape.tag} {attribute}={text!r}> must be {count} positive number(s)"
            )


def _package_dirs_for(urdf: Path, extra: list[str] | None) -> list[str]:
    # The URDF's own folder and its parent let ``package://<pkg>/...`` point at a sibling
    # package, as ROS tools allow.
    return [*(extra or []), *default_package_dirs(), str(urdf.parent), str(urdf.parent.parent)]


@dataclass
class RobotModel:
    """A robot: kinematic model, collision and visual geometry, and where they came from."""

    model: pin.Model
    collision_model: pin.GeometryModel
    visual_model: pin.GeometryModel
    urdf: Path
    root_joint: str
    meshes: list[Path] = field(default_factory=list)  # the mesh files it was built from

    @property
    def files(self) -> list[Path]:
        """The files the robot was built from: its URDF, then its meshes."""
        return [self.urdf, *self.meshes]

    @property
    def nq(self) -> int:
        return self.model.nq

    @property
    def nv(self) -> int:
        return self.model.nv

    def radius(self, horizontal: bool = False) -> float:
        """Radius (m) of a sphere centred at the root-joint origin enclosing the collision
        geometry — of a vertical cylinder about the root's z axis if ``horizontal`` (planar
        robots only rotate about z).

        Used as the default rotation weight of the metric: one radian of rotation then moves
        the farthest point of the body by about one metre of "distance".
        """
        data = self.model.createData()
        q = pin.neutral(self.model)
        gdata = self.collision_model.createData()
        pin.updateGeometryPlacements(self.model, data, self.collision_model, gdata, q)
        radius = 0.0
        root = data.oMi[1] if self.model.njoints > 1 else pin.SE3.Identity()
        for i, obj in enumerate(self.collision_model.geometryObjects):
            geometry = obj.geometry
            geometry.computeLocalAABB()
            aabb = geometry.aabb_local
            lo, hi = np.asarray(aabb.min_), np.asarray(aabb.max_)
            placement = root.actInv(gdata.oMg[i])
            for corner in np.array(np.meshgrid(*zip(lo, hi, strict=True))).T.reshape(-1, 3):
                point = placement.act(corner)
                radius = max(radius, float(np.linalg.norm(point[:2] if horizontal else point)))
        return radius

    def min_width(self) -> float | None:
        """Smallest width (m) of the robot's collision geometry: the least distance between
        two parallel planes enclosing it, taken over the facet normals of its convex hull —
        exact for boxes and prisms, at most a few per cent above the true width otherwise
        (which can lie along an edge-edge direction); spheres and cylinders are sampled.
        ``None`` for shapes without points to take (capsules, cones, half-spaces...).

        Cheap, and enough to tell a user that a passage is narrower than the robot.
        """
        from scipy.spatial import ConvexHull, QhullError

        data = self.model.createData()
        gdata = self.collision_model.createData()
        q = pin.neutral(self.model)
        pin.updateGeometryPlacements(self.model, data, self.collision_model, gdata, q)
        root = data.oMi[1] if self.model.njoints > 1 else pin.SE3.Identity()
        points = []
        for i, obj in enumerate(self.collision_model.geometryObjects):
            local = _shape_points(obj.geometry)
            if local is None:
                return None
            placement = root.actInv(gdata.oMg[i])
            points.append(local @ placement.rotation.T + placement.translation)
        cloud = np.concatenate(points)
        try:
            normals = ConvexHull(cloud).equations[:, :3]
        except QhullError:  # flat or degenerate: no volume, no width
            return 0.0
        projections = cloud @ normals.T
        return float((projections.max(axis=0) - projections.min(axis=0)).min())


def _shape_points(shape) -> np.ndarray | None:
    """Points whose convex hull is (or samples) a Coal shape, in its own frame."""
    if isinstance(shape, coal.Box):
        h = np.asarray(shape.halfSide)
        return np.array(np.meshgrid(*zip(-h, h, strict=True))).T.reshape(-1, 3)
    if isinstance(shape, coal.Sphere):
        n = 400
        z = np.linspace(-1.0, 1.0, n)
        phi = np.pi * (3.0 - np.sqrt(5.0)) * np.arange(n)
        r = np.sqrt(1.0 - z**2)
        return shape.radius * np.column_stack([r * np.cos(phi), r * np.sin(phi), z])
    if isinstance(shape, coal.Cylinder):
        a = np.linspace(0.0, 2.0 * np.pi, 128, endpoint=False)
        rim = np.column_stack([shape.radius * np.cos(a), shape.radius * np.sin(a)])
        ends = (-shape.halfLength, shape.halfLength)
        return np.vstack([np.column_stack([rim, np.full(len(a), z)]) for z in ends])
    if isinstance(shape, coal.BVHModelBase):
        return np.asarray(shape.vertices())
    return None


def load_robot(
    urdf: str | Path, root_joint: str, package_dirs: list[str] | None = None
) -> RobotModel:
    """Load ``urdf`` with ``root_joint`` (``freeflyer``, ``planar`` or ``translation2d``)."""
    urdf = Path(urdf).expanduser().resolve()
    joint = make_root_joint(root_joint)
    dirs = _package_dirs_for(urdf, package_dirs)
    _, meshes = _check_urdf(urdf, dirs)
    try:
        model = pin.buildModelFromUrdf(str(urdf), joint)
        collision = pin.buildGeomFromUrdf(
            model, str(urdf), pin.GeometryType.COLLISION, package_dirs=dirs
        )
        visual = pin.buildGeomFromUrdf(model, str(urdf), pin.GeometryType.VISUAL, package_dirs=dirs)
    except (ValueError, RuntimeError) as exc:
        raise ModelError(f"{urdf}: Pinocchio could not build the model: {exc}") from exc
    if len(collision.geometryObjects) == 0:
        raise ModelError(f"{urdf}: the robot has no <collision> geometry: nothing to check")
    model.name = model.name or urdf.stem
    return RobotModel(model, collision, visual, urdf, root_joint, meshes)


@dataclass
class Scene:
    """Obstacles: geometries fixed in the world, loaded from URDFs of fixed links."""

    urdfs: list[Path] = field(default_factory=list)
    collision_objects: list[pin.GeometryObject] = field(default_factory=list)
    visual_objects: list[pin.GeometryObject] = field(default_factory=list)
    meshes: list[Path] = field(default_factory=list)  # the mesh files of its URDFs

    @property
    def files(self) -> list[Path]:
        """The files the scene was built from: its URDFs, then their meshes."""
        return [*self.urdfs, *self.meshes]


def _world_objects(urdf: Path, kind: pin.GeometryType, dirs: list[str]) -> list[pin.GeometryObject]:
    model = pin.buildModelFromUrdf(str(urdf))
    if model.nq != 0:
        names = [model.names[i] for i in range(1, model.njoints)]
        raise ModelError(
            f"{urdf}: a scene URDF must contain fixed joints only; movable joints: {names}"
        )
    geometry = pin.buildGeomFromUrdf(model, str(urdf), kind, package_dirs=dirs)
    objects = []
    for obj in geometry.geometryObjects:
        # Fixed links only: every geometry hangs from the universe joint and its placement,
        # relative to that joint, is already its world placement.
        placement = obj.placement
        world = pin.GeometryObject(obj)
        world.name = f"{urdf.stem}/{obj.name}"
        world.parentJoint = 0
        world.parentFrame = 0
        world.placement = placement
        objects.append(world)
    return objects


def load_scene(urdfs: list[str | Path], package_dirs: list[str] | None = None) -> Scene:
    """Load obstacle URDFs (fixed links only) into world-fixed geometry objects."""
    scene = Scene()
    for entry in urdfs:
        urdf = Path(entry).expanduser().resolve()
        dirs = _package_dirs_for(urdf, package_dirs)
        _, meshes = _check_urdf(urdf, dirs)
        try:
            scene.collision_objects += _world_objects(urdf, pin.GeometryType.COLLISION, dirs)
            scene.visual_objects += _world_objects(urdf, pin.GeometryType.VISUAL, dirs)
        except (ValueError, RuntimeError) as exc:
            raise ModelError(f"{urdf}: Pinocchio could not build the scene: {exc}") from exc
        scene.urdfs.append(urdf)
        scene.meshes += [m for m in meshes if m not in scene.meshes]
    return scene


def build_collision_model(robot: RobotModel, scene: Scene) -> pin.GeometryModel:
    """One geometry model holding the robot's and the scene's collision objects.

    Collision pairs: every robot geometry against every obstacle. Robots here are single
    rigid bodies; for articulated robots, pairs between geometries of non-adjacent bodies
    are added too (self-collision), adjacent bodies being allowed to touch.
    """
    geom = pin.GeometryModel()
    robot_ids = [
        geom.addGeometryObject(pin.GeometryObject(o)) for o in robot.collision_model.geometryObjects
    ]
    obstacle_ids = [geom.addGeometryObject(pin.GeometryObject(o)) for o in scene.collision_objects]
    for r in robot_ids:
        for o in obstacle_ids:
            geom.addCollisionPair(pin.CollisionPair(r, o))
    model = robot.model
    for a in robot_ids:
        for b in robot_ids:
            ja, jb = geom.geometryObjects[a].parentJoint, geom.geometryObjects[b].parentJoint
            if a < b and ja != jb and model.parents[ja] != jb and model.parents[jb] != ja:
                geom.addCollisionPair(pin.CollisionPair(a, b))
    return geom


def build_visual_model(robot: RobotModel, scene: Scene) -> pin.GeometryModel:
    """The robot's and the scene's visual objects in one geometry model (for the viewer)."""
    geom = pin.GeometryModel()
    for obj in [*robot.visual_model.geometryObjects, *scene.visual_objects]:
        geom.addGeometryObject(pin.GeometryObject(obj))
    return geom
