"""Named generators of parametric scenes, returning URDF text.

A scene generator is a function of keyword-only float parameters that returns the XML of
a URDF of **fixed links** (one root link, fixed joints to the others, the HPP way to
describe obstacles) whose collision geometries are URDF primitives. Problem files name
a generator and its parameters::

    [scene]
    generator = "wall_with_hole"
    [scene.parameters]
    hole_size = 0.34

and :func:`generate` turns them into URDF text::

    >>> from hpp_irrt.scene_generators import generate
    >>> urdf_xml = generate("wall_with_hole", hole_size=0.30)

Generators are registered in :data:`GENERATORS` (name -> function). Every argument is
validated: a bad value raises :class:`ValueError` naming the parameter and the value, an
unknown parameter raises :class:`TypeError`, an unknown generator :class:`KeyError`.

:class:`UrdfBuilder` is the small helper the generators (and the scripts that make the
shipped scenes, ``scenes/*/make_*.py``) use to write such URDFs.
"""

from __future__ import annotations

import inspect
import math
import numbers
import xml.etree.ElementTree as ET
from collections.abc import Callable, Sequence

__all__ = [
    "GENERATORS",
    "PASSAGES",
    "UrdfBuilder",
    "generate",
    "parameter_value",
    "passage_warning",
    "wall_with_hole",
]

Vector3 = Sequence[float]


def _fmt(value: float) -> str:
    """A float written compactly and exactly enough for URDF (1e-9 m)."""
    text = f"{float(value):.9f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def _vec(values: Sequence[float]) -> str:
    return " ".join(_fmt(v) for v in values)


class UrdfBuilder:
    """Writes a URDF of fixed links with primitive (or mesh) geometries.

    Every obstacle is a link hung from the root link by a fixed joint whose origin is the
    obstacle's placement; its collision and visual geometries sit at the link origin. The
    root link itself carries no geometry.

    >>> b = UrdfBuilder("scene", root_link="world_root")
    >>> b.material("grey", (0.5, 0.5, 0.5, 1.0))
    >>> b.box("table_top", size=(1.2, 0.8, 0.04), xyz=(0.0, 0.0, 0.74), material="grey")
    >>> xml_text = b.to_string()
    """

    def __init__(self, name: str, root_link: str = "root", comment: str | None = None) -> None:
        self.name = name
        self.root_link = root_link
        self.comment = comment
        self._robot = ET.Element("robot", name=name)
        self._materials: dict[str, tuple[float, ...]] = {}
        self._links: set[str] = set()
        self._add_link(root_link)

    # -- structure -----------------------------------------------------------------------

    def material(self, name: str, rgba: Sequence[float]) -> None:
        """Declare a named colour (RGBA in [0, 1]); visuals refer to it by name."""
        rgba_t = tuple(float(c) for c in rgba)
        if len(rgba_t) != 4:
            raise ValueError(f"material {name!r}: rgba must have 4 values, got {rgba!r}")
        if name in self._materials:
            if self._materials[name] != rgba_t:
                raise ValueError(f"material {name!r} declared twice with different colours")
            return
        self._materials[name] = rgba_t
        element = ET.Element("material", name=name)
        ET.SubElement(element, "color", rgba=_vec(rgba_t))
        # Global materials come first, before the links, as urdfdom expects.
        index = sum(1 for child in self._robot if child.tag == "material")
        self._robot.insert(index, element)

    def _add_link(self, name: str) -> ET.Element:
        if name in self._links:
            raise ValueError(f"link {name!r} already exists in URDF {self.name!r}")
        self._links.add(name)
        return ET.SubElement(self._robot, "link", name=name)

    def _fixed_link(self, name: str, xyz: Vector3, rpy: Vector3, parent: str | None) -> ET.Element:
        parent = parent or self.root_link
        if parent not in self._links:
            raise ValueError(f"link {name!r}: parent link {parent!r} does not exist")
        link = self._add_link(name)
        joint = ET.SubElement(self._robot, "joint", name=f"{name}_joint", type="fixed")
        ET.SubElement(joint, "parent", link=parent)
        ET.SubElement(joint, "child", link=name)
        ET.SubElement(joint, "origin", xyz=_vec(xyz), rpy=_vec(rpy))
        return link

    @staticmethod
    def _geometry(parent: ET.Element, kind: str, attributes: dict[str, str]) -> None:
        geometry = ET.SubElement(parent, "geometry")
        ET.SubElement(geometry, kind, **attributes)

    def _visual_collision(
        self,
        link: ET.Element,
        kind: str,
        attributes: dict[str, str],
        material: str | None,
        visual: bool,
        collision: bool,
        xyz: Vector3 = (0.0, 0.0, 0.0),
        rpy: Vector3 = (0.0, 0.0, 0.0),
    ) -> None:
        name = link.get("name")
        if visual:
            v = ET.SubElement(link, "visual", name=f"{name}_visual_{len(link.findall('visual'))}")
            ET.SubElement(v, "origin", xyz=_vec(xyz), rpy=_vec(rpy))
            self._geometry(v, kind, attributes)
            if material is not None:
                if material not in self._materials:
                    raise ValueError(f"link {name!r}: unknown material {material!r}")
                ET.SubElement(v, "material", name=material)
        if collision:
            index = len(link.findall("collision"))
            c = ET.SubElement(link, "collision", name=f"{name}_collision_{index}")
            ET.SubElement(c, "origin", xyz=_vec(xyz), rpy=_vec(rpy))
            self._geometry(c, kind, attributes)

    # -- primitives ----------------------------------------------------------------------

    def box(
        self,
        name: str,
        size: Vector3,
        xyz: Vector3,
        rpy: Vector3 = (0.0, 0.0, 0.0),
        material: str | None = None,
        parent: str | None = None,
        visual: bool = True,
        collision: bool = True,
    ) -> None:
        """A box link of full extents ``size`` centred at ``xyz`` (rotated by ``rpy``)."""
        if any(not (s > 0.0 and math.isfinite(s)) for s in size):
            raise ValueError(f"box {name!r}: sizes must be finite and > 0, got {tuple(size)!r}")
        link = self._fixed_link(name, xyz, rpy, parent)
        self._visual_collision(link, "box", {"size": _vec(size)}, material, visual, collision)

    def box_between(
        self,
        name: str,
        lower: Vector3,
        upper: Vector3,
        material: str | None = None,
        parent: str | None = None,
        visual: bool = True,
        collision: bool = True,
    ) -> None:
        """An axis-aligned box link spanning ``lower`` to ``upper`` (corner coordinates)."""
        size = [hi - lo for lo, hi in zip(lower, upper, strict=True)]
        centre = [(lo + hi) / 2.0 for lo, hi in zip(lower, upper, strict=True)]
        self.box(
            name, size, centre, material=material, parent=parent, visual=visual, collision=collision
        )

    def cylinder(
        self,
        name: str,
        radius: float,
        length: float,
        xyz: Vector3,
        rpy: Vector3 = (0.0, 0.0, 0.0),
        material: str | None = None,
        parent: str | None = None,
        visual: bool = True,
        collision: bool = True,
    ) -> None:
        """A cylinder link (axis = the link's z axis, rotated by ``rpy``) centred at ``xyz``."""
        if not (radius > 0.0 and length > 0.0 and math.isfinite(radius + length)):
            raise ValueError(
                f"cylinder {name!r}: radius and length must be > 0, got {radius!r}, {length!r}"
            )
        link = self._fixed_link(name, xyz, rpy, parent)
        attributes = {"radius": _fmt(radius), "length": _fmt(length)}
        self._visual_collision(link, "cylinder", attributes, material, visual, collision)

    def sphere(
        self,
        name: str,
        radius: float,
        xyz: Vector3,
        material: str | None = None,
        parent: str | None = None,
        visual: bool = True,
        collision: bool = True,
    ) -> None:
        """A sphere link centred at ``xyz``."""
        if not (radius > 0.0 and math.isfinite(radius)):
            raise ValueError(f"sphere {name!r}: radius must be > 0, got {radius!r}")
        link = self._fixed_link(name, xyz, (0.0, 0.0, 0.0), parent)
        self._visual_collision(
            link, "sphere", {"radius": _fmt(radius)}, material, visual, collision
        )

    def mesh_visual(
        self,
        name: str,
        filename: str,
        xyz: Vector3 = (0.0, 0.0, 0.0),
        rpy: Vector3 = (0.0, 0.0, 0.0),
        material: str | None = None,
        parent: str | None = None,
    ) -> None:
        """A visual-only mesh link (``filename`` relative to the URDF file, or a URI)."""
        link = self._fixed_link(name, xyz, rpy, parent)
        self._visual_collision(link, "mesh", {"filename": filename}, material, True, False)

    # -- output --------------------------------------------------------------------------

    def to_string(self) -> str:
        """The URDF XML text (indented, with an XML declaration)."""
        tree = ET.ElementTree(self._robot)
        ET.indent(tree, space="  ")
        header = '<?xml version="1.0"?>\n'
        if self.comment:
            text = self.comment.replace("--", "- -")
            header += "<!--\n" + "\n".join(f"  {line}".rstrip() for line in text.splitlines())
            header += "\n-->\n"
        return header + ET.tostring(self._robot, encoding="unicode") + "\n"


def parameter_value(text: str) -> float | int | str:
    """A parameter value written as text (``"0.3"``, ``"2"``): a number when it reads as one."""
    for cast in (int, float):
        try:
            return cast(text)
        except ValueError:
            continue
    return text


def _real(name: str, value: object) -> float:
    """``value`` as a finite float, or a ValueError / TypeError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"parameter {name!r} must be a number, got {value!r}")
    result = float(value)
    if not math.isfinite(result):
        raise ValueError(f"parameter {name!r} must be finite, got {value!r}")
    return result


def wall_with_hole(
    hole_size: float = 0.34, wall_thickness: float = 0.1, wall_extent: float = 2.0
) -> str:
    """A square wall with a centred square hole: the "hole" benchmark scene.

    The wall is perpendicular to x, centred at x = 0 (x in [-thickness/2, thickness/2]),
    and spans y, z in [-wall_extent/2, wall_extent/2]. It is made of 4 boxes (links
    ``wall_top``, ``wall_bottom``, ``wall_left``, ``wall_right`` hung from the root link
    ``wall``) around a hole of side ``hole_size`` centred on the x axis.

    Args:
        hole_size: side of the square hole, metres, in (0, wall_extent).
        wall_thickness: thickness of the wall along x, metres, > 0.
        wall_extent: side of the square wall, metres, > 0.

    Raises:
        ValueError: a parameter is out of range (the message names it and its value).
        TypeError: a parameter is not a number.
    """
    hole = _real("hole_size", hole_size)
    thickness = _real("wall_thickness", wall_thickness)
    extent = _real("wall_extent", wall_extent)
    if extent <= 0.0:
        raise ValueError(f"parameter 'wall_extent' must be > 0, got {wall_extent!r}")
    if thickness <= 0.0:
        raise ValueError(f"parameter 'wall_thickness' must be > 0, got {wall_thickness!r}")
    if not 0.0 < hole < extent:
        raise ValueError(
            f"parameter 'hole_size' must be in (0, wall_extent = {extent:g}), got {hole_size!r}"
        )
    h, e, t = hole / 2.0, extent / 2.0, thickness / 2.0
    comment = (
        f"Generated by hpp_irrt.scene_generators.wall_with_hole(hole_size={_fmt(hole)}, "
        f"wall_thickness={_fmt(thickness)}, wall_extent={_fmt(extent)}).\n"
        f"Wall perpendicular to x at x = 0, spanning y, z in [{_fmt(-e)}, {_fmt(e)}], with a "
        f"centred square hole of side {_fmt(hole)} m."
    )
    b = UrdfBuilder("wall_with_hole", root_link="wall", comment=comment)
    b.material("wall_grey", (0.72, 0.72, 0.75, 1.0))
    # Top and bottom span the full width; left and right fill the band of the hole.
    b.box_between("wall_top", (-t, -e, h), (t, e, e), material="wall_grey")
    b.box_between("wall_bottom", (-t, -e, -e), (t, e, -h), material="wall_grey")
    b.box_between("wall_left", (-t, h, -h), (t, e, h), material="wall_grey")
    b.box_between("wall_right", (-t, -e, -h), (t, -h, h), material="wall_grey")
    return b.to_string()


GENERATORS: dict[str, Callable[..., str]] = {
    "wall_with_hole": wall_with_hole,
}
"""The registry: generator name -> function of keyword parameters returning URDF XML."""


PASSAGES: dict[str, str] = {
    "wall_with_hole": "hole_size",
}
"""Generator name -> its parameter that is the width (m) of the scene's narrowest passage."""


def passage_warning(
    name: str, params: dict[str, float], robot_width: float | None, margin: float = 0.0
) -> str | None:
    """A message if the narrowest passage of generator ``name`` is narrower than the robot.

    ``robot_width`` is the robot's smallest width (m; ``None``: unknown, no message) and
    ``margin`` the security margin kept around it on both sides.
    """
    parameter = PASSAGES.get(name)
    if parameter is None or robot_width is None or name not in GENERATORS:
        return None
    default = inspect.signature(GENERATORS[name]).parameters[parameter].default
    width = float(params.get(parameter, default))
    needed = robot_width + 2.0 * margin
    if width >= needed:
        return None
    margin_text = f", plus twice the {margin * 1000:.1f} mm security margin" if margin else ""
    return (
        f"the passage of the {name} scene ({parameter} = {width:g} m) is narrower than the "
        f"robot ({robot_width:g} m at its narrowest{margin_text}): no path goes through it"
    )


def generate(name: str, **params: float) -> str:
    """URDF XML of the scene made by generator ``name`` with keyword ``params``.

    Raises:
        KeyError: ``name`` is not a registered generator (the message lists the known ones).
        TypeError: a parameter is not one of the generator's (the message names it and lists
            the accepted ones), or is not a number.
        ValueError: a parameter value is out of range.
    """
    try:
        function = GENERATORS[name]
    except KeyError:
        known = ", ".join(sorted(GENERATORS)) or "(none)"
        raise KeyError(f"unknown scene generator {name!r}; known generators: {known}") from None
    accepted = list(inspect.signature(function).parameters)
    for key in params:
        if key not in accepted:
            raise TypeError(
                f"scene generator {name!r} has no parameter {key!r}; "
                f"its parameters are: {', '.join(accepted)}"
            )
    return function(**params)
