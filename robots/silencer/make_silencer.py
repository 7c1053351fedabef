"""Make the automotive rear silencer (muffler): ``meshes/silencer.stl`` and ``silencer.urdf``.

Run it again after changing the dimensions below (``python make_silencer.py``); it needs
numpy and trimesh only, and overwrites both files next to this script, and
``silencer_x100.urdf``, the same silencer in centimetres (``scenes/tools/scale_urdf.py``).

The silencer is ONE rigid link named ``silencer``. Its frame is at the centre of the
canister, x along the canister's length, y across its width, z across its height:

* an oval (stadium-section) canister, 0.45 m long, 0.30 m wide, 0.14 m high;
* an inlet pipe (diameter 50 mm) leaving the -x end cap, straight for 0.16 m, then bent
  towards -y and up (it comes from the intermediate pipe, at the front of the car once
  mounted transversally);
* an outlet tailpipe (diameter 50 mm) leaving the +x end cap, straight, then bent
  towards +y and down, ending in a 60 mm tip.

Overall envelope: about 1.17 m along x, 0.31 m along y, 0.21 m along z.

Collision geometry is made of URDF primitives only (cheap for Coal): the canister is a box
plus two cylinders along x (exactly the stadium), each pipe is two cylinders with a sphere
at the bend, the tip one more cylinder. The collision pipes are ``COLLISION_MARGIN``
thicker than the visual ones, so that they cover the mesh's rounded bends. The visual
geometry is the mesh, referenced by a path relative to the URDF (``meshes/silencer.stl``).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import trimesh

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent.parent))

# --- Dimensions (metres) -----------------------------------------------------------------
CANISTER_LENGTH = 0.45  # along x
CANISTER_WIDTH = 0.30  # along y (the stadium's flat sides are horizontal)
CANISTER_HEIGHT = 0.14  # along z
PIPE_RADIUS = 0.025  # 50 mm pipes
TIP_RADIUS = 0.030  # 60 mm tailpipe tip
TIP_LENGTH = 0.07
BEND_RADIUS = 0.07  # centre-line radius of the mesh's pipe bends
COLLISION_MARGIN = 0.003  # collision pipes are this much thicker than the visual ones

# Pipe centre lines (polylines in the silencer frame). Each starts inside the canister.
INLET = [(-0.20, -0.07, 0.02), (-0.385, -0.07, 0.02), (-0.56, -0.14, 0.06)]
TAILPIPE = [(0.20, 0.06, -0.02), (0.40, 0.06, -0.02), (0.52, 0.10, -0.075)]

MASS = 9.0  # kg, a steel rear silencer

# -----------------------------------------------------------------------------------------


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _filleted_polyline(points: list[tuple[float, float, float]], radius: float) -> np.ndarray:
    """Dense centre line of a polyline whose corners are replaced by circular arcs."""
    p = [np.asarray(q, dtype=float) for q in points]
    out: list[np.ndarray] = [p[0]]
    for i in range(1, len(p) - 1):
        a, b, c = p[i - 1], p[i], p[i + 1]
        u, w = _unit(b - a), _unit(c - b)
        angle = math.acos(float(np.clip(np.dot(u, w), -1.0, 1.0)))
        if angle < 1e-6:
            out.append(b)
            continue
        tangent = radius * math.tan(angle / 2.0)
        tangent = min(tangent, 0.45 * np.linalg.norm(b - a), 0.45 * np.linalg.norm(c - b))
        r = tangent / math.tan(angle / 2.0)
        start, end = b - u * tangent, b + w * tangent
        normal = _unit(w - u)  # towards the centre of the arc
        centre = start + normal * r
        n = max(4, int(math.degrees(angle) / 5.0))
        v0, v1 = start - centre, end - centre
        for k in range(n + 1):
            t = k / n
            # Slerp between the two radius vectors.
            v = (math.sin((1 - t) * angle) * v0 + math.sin(t * angle) * v1) / math.sin(angle)
            out.append(centre + v)
    out.append(p[-1])
    # Densify straight parts a little, for nicer shading.
    dense = [out[0]]
    for q in out[1:]:
        d = np.linalg.norm(q - dense[-1])
        steps = max(1, int(d / 0.04))
        for k in range(1, steps + 1):
            dense.append(dense[-1] + (q - dense[-1]) * (1.0 / (steps - k + 1)))
    return np.array(dense)


def _tube(path: np.ndarray, radius: float, segments: int = 28) -> trimesh.Trimesh:
    """A closed tube of ``radius`` swept along ``path`` (parallel-transport frames)."""
    tangents = np.gradient(path, axis=0)
    tangents /= np.linalg.norm(tangents, axis=1, keepdims=True)
    ref = np.array([0.0, 0.0, 1.0]) if abs(tangents[0][2]) < 0.9 else np.array([0.0, 1.0, 0.0])
    n = _unit(np.cross(tangents[0], ref))
    rings = []
    angles = np.linspace(0.0, 2.0 * math.pi, segments, endpoint=False)
    for i, (point, t) in enumerate(zip(path, tangents, strict=True)):
        if i > 0:
            n = _unit(n - np.dot(n, t) * t)
        b = np.cross(t, n)
        rings.append(point + radius * (np.outer(np.cos(angles), n) + np.outer(np.sin(angles), b)))
    vertices = np.vstack([*rings, path[0][None], path[-1][None]])
    faces = []
    m = len(rings)
    for i in range(m - 1):
        for j in range(segments):
            a, b = i * segments + j, i * segments + (j + 1) % segments
            c, d = a + segments, b + segments
            faces += [[a, b, d], [a, d, c]]
    first, last = m * segments, m * segments + 1
    for j in range(segments):
        faces.append([first, (j + 1) % segments, j])
        faces.append([last, (m - 1) * segments + j, (m - 1) * segments + (j + 1) % segments])
    return trimesh.Trimesh(vertices=vertices, faces=np.array(faces), process=True)


def _stadium(width: float, height: float, n_arc: int = 16) -> np.ndarray:
    """Counter-clockwise stadium outline (y, z) of the given full width and height."""
    r = height / 2.0
    half_flat = width / 2.0 - r
    pts = []
    for k in range(n_arc + 1):  # right arc, from bottom to top
        a = -math.pi / 2.0 + math.pi * k / n_arc
        pts.append((half_flat + r * math.cos(a), r * math.sin(a)))
    for k in range(n_arc + 1):  # left arc, from top to bottom
        a = math.pi / 2.0 + math.pi * k / n_arc
        pts.append((-half_flat + r * math.cos(a), r * math.sin(a)))
    return np.array(pts)


def _canister() -> trimesh.Trimesh:
    """The oval canister, lofted along x with rolled seams at both end caps."""
    half = CANISTER_LENGTH / 2.0
    outline = _stadium(CANISTER_WIDTH, CANISTER_HEIGHT)
    # (x, scale) stations: inset end caps, a rolled seam bead, then the shell.
    stations = [
        (-half, 0.93),
        (-half + 0.004, 0.985),
        (-half + 0.010, 1.0),
        (-half + 0.016, 0.99),
        (-half + 0.024, 1.0),
        (half - 0.024, 1.0),
        (half - 0.016, 0.99),
        (half - 0.010, 1.0),
        (half - 0.004, 0.985),
        (half, 0.93),
    ]
    k = len(outline)
    rings = [
        np.column_stack([np.full(k, x), s * outline[:, 0], s * outline[:, 1]]) for x, s in stations
    ]
    vertices = np.vstack([*rings, [[-half, 0.0, 0.0]], [[half, 0.0, 0.0]]])
    faces = []
    for i in range(len(rings) - 1):
        for j in range(k):
            a, b = i * k + j, i * k + (j + 1) % k
            c, d = a + k, b + k
            faces += [[a, d, b], [a, c, d]]
    first, last = len(rings) * k, len(rings) * k + 1
    for j in range(k):
        faces.append([first, j, (j + 1) % k])
        faces.append([last, (len(rings) - 1) * k + (j + 1) % k, (len(rings) - 1) * k + j])
    mesh = trimesh.Trimesh(vertices=vertices, faces=np.array(faces), process=True)
    mesh.fix_normals()
    return mesh


def _tip_start() -> tuple[np.ndarray, np.ndarray]:
    a, b = np.asarray(TAILPIPE[-2], float), np.asarray(TAILPIPE[-1], float)
    return b, _unit(b - a)


def build_mesh() -> trimesh.Trimesh:
    """The visual mesh of the silencer, in the link frame."""
    parts = [_canister()]
    for line in (INLET, TAILPIPE):
        parts.append(_tube(_filleted_polyline(line, BEND_RADIUS), PIPE_RADIUS))
    start, direction = _tip_start()
    tip = np.array([start - 0.02 * direction, start + TIP_LENGTH * direction])
    parts.append(_tube(tip, TIP_RADIUS))
    # Two hanger pins welded on the canister (small, inside the collision envelope).
    for y in (-0.06, 0.06):
        pin_mesh = trimesh.creation.cylinder(radius=0.006, height=0.03)
        pin_mesh.apply_translation((0.0, y, CANISTER_HEIGHT / 2.0 - 0.016))
        parts.append(pin_mesh)
    mesh = trimesh.util.concatenate(parts)
    return mesh


# --- URDF --------------------------------------------------------------------------------


def _rpy_of_z_to(direction: np.ndarray) -> tuple[float, float, float]:
    """Roll, pitch, yaw (URDF fixed-axis convention) rotating the z axis onto ``direction``."""
    d = _unit(direction)
    # R = Rz(yaw) Ry(pitch): Ry(pitch) z = (sin p, 0, cos p), then Rz(yaw) turns it.
    pitch = math.acos(float(np.clip(d[2], -1.0, 1.0)))
    yaw = math.atan2(d[1], d[0]) if math.hypot(d[0], d[1]) > 1e-12 else 0.0
    return 0.0, pitch, yaw


def _f(v: float) -> str:
    text = f"{v:.6f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def _v(values) -> str:
    return " ".join(_f(float(c)) for c in values)


def _collision_cylinder(name: str, a: np.ndarray, b: np.ndarray, radius: float) -> str:
    centre = (a + b) / 2.0
    rpy = _rpy_of_z_to(b - a)
    length = float(np.linalg.norm(b - a))
    return (
        f'    <collision name="{name}">\n'
        f'      <origin xyz="{_v(centre)}" rpy="{_v(rpy)}"/>\n'
        f'      <geometry><cylinder radius="{_f(radius)}" length="{_f(length)}"/></geometry>\n'
        f"    </collision>\n"
    )


def _collision_sphere(name: str, centre: np.ndarray, radius: float) -> str:
    return (
        f'    <collision name="{name}">\n'
        f'      <origin xyz="{_v(centre)}" rpy="0 0 0"/>\n'
        f'      <geometry><sphere radius="{_f(radius)}"/></geometry>\n'
        f"    </collision>\n"
    )


def build_urdf(mesh: trimesh.Trimesh) -> str:
    """The URDF text: one link, mesh visual, primitive collisions."""
    r_can = CANISTER_HEIGHT / 2.0
    flat = CANISTER_WIDTH - CANISTER_HEIGHT
    r_pipe = PIPE_RADIUS + COLLISION_MARGIN
    collisions = [
        '    <collision name="canister_box">\n'
        '      <origin xyz="0 0 0" rpy="0 0 0"/>\n'
        f'      <geometry><box size="{_v((CANISTER_LENGTH, flat, CANISTER_HEIGHT))}"/></geometry>\n'
        "    </collision>\n"
    ]
    for side, y in (("left", flat / 2.0), ("right", -flat / 2.0)):
        a = np.array([-CANISTER_LENGTH / 2.0, y, 0.0])
        b = np.array([CANISTER_LENGTH / 2.0, y, 0.0])
        collisions.append(_collision_cylinder(f"canister_{side}_cylinder", a, b, r_can))
    for pipe, line in (("inlet", INLET), ("tailpipe", TAILPIPE)):
        pts = [np.asarray(p, float) for p in line]
        for i in range(len(pts) - 1):
            collisions.append(_collision_cylinder(f"{pipe}_{i}", pts[i], pts[i + 1], r_pipe))
            if i + 1 < len(pts) - 1:
                collisions.append(_collision_sphere(f"{pipe}_bend_{i}", pts[i + 1], r_pipe))
    start, direction = _tip_start()
    collisions.append(
        _collision_cylinder(
            "tailpipe_tip",
            start - 0.02 * direction,
            start + TIP_LENGTH * direction,
            TIP_RADIUS + COLLISION_MARGIN,
        )
    )

    lo, hi = mesh.bounds
    # Inertia of the canister as a solid box of the same mass (good enough).
    ixx = MASS / 12.0 * (CANISTER_WIDTH**2 + CANISTER_HEIGHT**2)
    iyy = MASS / 12.0 * (CANISTER_LENGTH**2 + CANISTER_HEIGHT**2)
    izz = MASS / 12.0 * (CANISTER_LENGTH**2 + CANISTER_WIDTH**2)
    return (
        '<?xml version="1.0"?>\n'
        "<!--\n"
        '  Automotive rear silencer (muffler), one rigid link "silencer".\n'
        "  GENERATED by make_silencer.py (next to this file): edit the script, not this file.\n"
        "  Frame: origin at the canister centre, x along the canister, y across, z up.\n"
        f"  Canister {CANISTER_LENGTH} x {CANISTER_WIDTH} x {CANISTER_HEIGHT} m (stadium),\n"
        f"  pipes diameter {2 * PIPE_RADIUS} m. Mesh bounds: x [{lo[0]:.3f}, {hi[0]:.3f}], "
        f"y [{lo[1]:.3f}, {hi[1]:.3f}], z [{lo[2]:.3f}, {hi[2]:.3f}].\n"
        "  Visual: meshes/silencer.stl (path relative to this file).\n"
        "  Collision: primitives only (box, cylinders, spheres), pipes\n"
        f"  {COLLISION_MARGIN * 1000:.0f} mm thicker than drawn.\n"
        "-->\n"
        '<robot name="silencer">\n'
        '  <material name="silencer_steel">\n'
        '    <color rgba="0.62 0.63 0.66 1"/>\n'
        "  </material>\n"
        '  <link name="silencer">\n'
        "    <inertial>\n"
        '      <origin xyz="0 0 0" rpy="0 0 0"/>\n'
        f'      <mass value="{_f(MASS)}"/>\n'
        f'      <inertia ixx="{_f(ixx)}" ixy="0" ixz="0" '
        f'iyy="{_f(iyy)}" iyz="0" izz="{_f(izz)}"/>\n'
        "    </inertial>\n"
        '    <visual name="silencer_visual">\n'
        '      <origin xyz="0 0 0" rpy="0 0 0"/>\n'
        '      <geometry><mesh filename="meshes/silencer.stl"/></geometry>\n'
        '      <material name="silencer_steel"/>\n'
        "    </visual>\n" + "".join(collisions) + "  </link>\n</robot>\n"
    )


def main() -> None:
    mesh = build_mesh()
    (HERE / "meshes").mkdir(exist_ok=True)
    mesh.export(HERE / "meshes" / "silencer.stl")
    (HERE / "silencer.urdf").write_text(build_urdf(mesh))
    # The same silencer in centimetres, for the problem silencer_x100.
    from scenes.tools.scale_urdf import scale_file

    scale_file(HERE / "silencer.urdf", HERE / "silencer_x100.urdf", 100.0)


if __name__ == "__main__":
    main()
