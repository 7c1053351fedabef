"""Make ``apartment.urdf``: a 10 m x 8 m flat with five rooms and furniture.

Run it again after changing the layout below (``python make_apartment.py``); it
overwrites ``apartment.urdf`` next to this script. It needs only this repository
(:class:`hpp_irrt.scene_generators.UrdfBuilder`).

Frame: x along the flat's length (0 to 10 m), y across (0 to 8 m), z up, the floor at
z = 0. The floor is drawn (visual only) but is NOT a collision object: the character
stands on it. Walls are 2.5 m high; outer walls 0.2 m thick (outside the 10 x 8
rectangle), interior walls 0.1 m thick, centred on x = 3.5, x = 6.5 and y = 4.5::

    y=8 +-------------+-----------+-------------+
        |  bedroom 1  |           |  bedroom 2  |
        |   (start)   D1   living D3            |
    4.5 +-------------+   table   +------D5-----+
        |   kitchen   D2  sofa    D4   study    |
        |             |           |   (goal)    |
    y=0 +-------------+-----------+-------------+
       x=0          x=3.5       x=6.5         x=10

Doors (gaps in the interior walls) are ``DOOR_WIDTH`` wide. The shipped problems
(``apartment.toml``, ``apartment_2d.toml``) start in bedroom 1 and end in the study:
through D1 and D4, around the dining table (or through D1, D3 and D5).

Every obstacle is a box (collision = the piece's bounding box); tables and chairs get
extra visual-only legs and backs.
"""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent.parent))

from hpp_irrt.scene_generators import UrdfBuilder  # noqa: E402

# --- Layout (metres) ---------------------------------------------------------------------
LENGTH, WIDTH = 10.0, 8.0  # inner size of the flat, x and y
WALL_HEIGHT = 2.5
OUTER_WALL = 0.2
INNER_WALL = 0.1
WALL_X = (3.5, 6.5)  # interior walls along y (the living room between them)
WALL_Y = 4.5  # interior walls along x (left and right of the living room)
DOOR_WIDTH = 0.9

# Doors: (wall, centre along the wall). "x=3.5" walls run along y, "y=4.5:left/right" along x.
DOORS = {
    "D1 bedroom 1 - living": ("x", WALL_X[0], 6.65),
    "D2 kitchen - living": ("x", WALL_X[0], 1.95),
    "D3 living - bedroom 2": ("x", WALL_X[1], 6.25),
    "D4 living - study": ("x", WALL_X[1], 1.45),
    "D5 bedroom 2 - study": ("y", WALL_Y, 7.95),
}

# Furniture: name -> (kind, lower corner (x, y), upper corner (x, y), height).
# Kinds set the colour and, for tables and chairs, the visual style.
FURNITURE = {
    # Living room (x 3.55-6.45, y 0-8): dining table and chairs in the middle, sofa corner.
    "dining_table": ("table", (4.35, 3.20), (5.25, 4.80), 0.75),
    "dining_chair_1": ("chair", (3.93, 3.38), (4.33, 3.78), 0.90),
    "dining_chair_2": ("chair", (3.93, 4.22), (4.33, 4.62), 0.90),
    "dining_chair_3": ("chair", (5.27, 3.38), (5.67, 3.78), 0.90),
    "dining_chair_4": ("chair", (5.27, 4.22), (5.67, 4.62), 0.90),
    "sofa": ("sofa", (4.00, 0.05), (6.00, 0.95), 0.85),
    "coffee_table": ("table", (4.50, 1.25), (5.50, 1.75), 0.45),
    "armchair": ("sofa", (3.75, 6.95), (4.55, 7.75), 0.90),
    "bookshelf_living": ("cupboard", (6.05, 7.00), (6.45, 7.95), 2.00),
    "tv_cabinet": ("cupboard", (4.60, 7.55), (5.80, 7.95), 0.60),
    # Bedroom 1 (x 0-3.45, y 4.55-8).
    "double_bed": ("bed", (0.70, 6.00), (2.30, 8.00), 0.55),
    "bedside_table_1": ("cupboard", (0.20, 7.55), (0.65, 7.95), 0.55),
    "bedside_table_2": ("cupboard", (2.35, 7.55), (2.80, 7.95), 0.55),
    "wardrobe_1": ("cupboard", (0.20, 4.55), (1.80, 5.15), 2.10),
    "bedroom_chair": ("chair", (2.90, 4.65), (3.35, 5.10), 0.90),
    # Kitchen (x 0-3.45, y 0-4.45).
    "kitchen_counter": ("cupboard", (0.00, 0.40), (0.60, 3.60), 0.90),
    "fridge": ("cupboard", (0.00, 3.70), (0.65, 4.40), 1.80),
    "kitchen_counter_2": ("cupboard", (0.60, 0.00), (2.60, 0.60), 0.90),
    "kitchen_table": ("table", (1.70, 2.10), (2.50, 2.90), 0.75),
    "kitchen_chair_1": ("chair", (1.90, 1.60), (2.30, 2.00), 0.90),
    "kitchen_chair_2": ("chair", (1.90, 3.00), (2.30, 3.40), 0.90),
    # Bedroom 2 (x 6.55-10, y 4.55-8).
    "single_bed": ("bed", (8.00, 6.05), (10.00, 6.95), 0.50),
    "desk_bedroom": ("table", (6.70, 7.35), (7.90, 7.95), 0.75),
    "wardrobe_2": ("cupboard", (9.40, 4.60), (10.00, 5.80), 2.00),
    # Study (x 6.55-10, y 0-4.45).
    "desk_study": ("table", (9.05, 1.80), (9.75, 3.20), 0.75),
    "office_chair": ("chair", (8.55, 2.25), (9.00, 2.75), 1.00),
    "bookshelf_study": ("cupboard", (7.60, 0.00), (9.60, 0.40), 2.00),
    "study_armchair": ("sofa", (6.60, 3.30), (7.40, 4.10), 0.90),
}

COLOURS = {
    "wall": (0.93, 0.91, 0.86, 1.0),
    "floor": (0.74, 0.60, 0.44, 1.0),
    "table": (0.55, 0.36, 0.20, 1.0),
    "chair": (0.40, 0.26, 0.14, 1.0),
    "sofa": (0.30, 0.42, 0.60, 1.0),
    "bed": (0.85, 0.85, 0.92, 1.0),
    "cupboard": (0.70, 0.64, 0.55, 1.0),
}

# -----------------------------------------------------------------------------------------


def _wall_along_y(
    b: UrdfBuilder, name: str, x: float, y0: float, y1: float, thickness: float, doors: list[float]
) -> None:
    """Wall centred on x, from y0 to y1, with door gaps centred at ``doors``."""
    edges = [y0]
    for centre in sorted(doors):
        edges += [centre - DOOR_WIDTH / 2.0, centre + DOOR_WIDTH / 2.0]
    edges.append(y1)
    for k in range(0, len(edges), 2):
        a, c = edges[k], edges[k + 1]
        if c - a > 1e-6:
            b.box_between(
                f"{name}_{k // 2}",
                (x - thickness / 2.0, a, 0.0),
                (x + thickness / 2.0, c, WALL_HEIGHT),
                material="wall",
            )


def _wall_along_x(
    b: UrdfBuilder, name: str, y: float, x0: float, x1: float, thickness: float, doors: list[float]
) -> None:
    """Wall centred on y, from x0 to x1, with door gaps centred at ``doors``."""
    edges = [x0]
    for centre in sorted(doors):
        edges += [centre - DOOR_WIDTH / 2.0, centre + DOOR_WIDTH / 2.0]
    edges.append(x1)
    for k in range(0, len(edges), 2):
        a, c = edges[k], edges[k + 1]
        if c - a > 1e-6:
            b.box_between(
                f"{name}_{k // 2}",
                (a, y - thickness / 2.0, 0.0),
                (c, y + thickness / 2.0, WALL_HEIGHT),
                material="wall",
            )


def _furniture(
    b: UrdfBuilder,
    name: str,
    kind: str,
    lo: tuple[float, float],
    hi: tuple[float, float],
    height: float,
) -> None:
    (x0, y0), (x1, y1) = lo, hi
    if kind == "table":
        # Collision: the bounding box. Visual: a top and four legs.
        b.box_between(name, (x0, y0, 0.0), (x1, y1, height), material=kind, visual=False)
        top = 0.04
        b.box_between(
            f"{name}_top", (x0, y0, height - top), (x1, y1, height), material=kind, collision=False
        )
        leg = 0.05
        for i, (lx, ly) in enumerate(
            ((x0, y0), (x1 - leg, y0), (x0, y1 - leg), (x1 - leg, y1 - leg))
        ):
            b.box_between(
                f"{name}_leg_{i}",
                (lx, ly, 0.0),
                (lx + leg, ly + leg, height - top),
                material=kind,
                collision=False,
            )
    elif kind == "chair":
        seat = 0.46
        b.box_between(name, (x0, y0, 0.0), (x1, y1, height), material=kind, visual=False)
        b.box_between(
            f"{name}_seat", (x0, y0, seat - 0.05), (x1, y1, seat), material=kind, collision=False
        )
        b.box_between(
            f"{name}_base",
            (x0 + 0.05, y0 + 0.05, 0.0),
            (x1 - 0.05, y1 - 0.05, seat - 0.05),
            material=kind,
            collision=False,
        )
        b.box_between(
            f"{name}_back", (x0, y0, seat), (x0 + 0.05, y1, height), material=kind, collision=False
        )
    else:
        b.box_between(name, (x0, y0, 0.0), (x1, y1, height), material=kind)


def build() -> str:
    """The URDF text of the apartment."""
    b = UrdfBuilder(
        "apartment",
        root_link="apartment",
        comment=(
            "A 10 m x 8 m flat: bedroom 1, kitchen, living room (dining table), bedroom 2,\n"
            "study. GENERATED by make_apartment.py (next to this file): edit the script,\n"
            "not this file. Floor at z = 0 (visual only, not a collision object)."
        ),
    )
    for name, rgba in COLOURS.items():
        b.material(name, rgba)

    # The floor: drawn, not checked (the character stands on it).
    b.box_between(
        "floor",
        (-OUTER_WALL, -OUTER_WALL, -0.02),
        (LENGTH + OUTER_WALL, WIDTH + OUTER_WALL, 0.0),
        material="floor",
        collision=False,
    )

    # Outer walls, outside the LENGTH x WIDTH rectangle.
    t = OUTER_WALL
    b.box_between(
        "outer_wall_south", (-t, -t, 0.0), (LENGTH + t, 0.0, WALL_HEIGHT), material="wall"
    )
    b.box_between(
        "outer_wall_north", (-t, WIDTH, 0.0), (LENGTH + t, WIDTH + t, WALL_HEIGHT), material="wall"
    )
    b.box_between("outer_wall_west", (-t, 0.0, 0.0), (0.0, WIDTH, WALL_HEIGHT), material="wall")
    b.box_between(
        "outer_wall_east", (LENGTH, 0.0, 0.0), (LENGTH + t, WIDTH, WALL_HEIGHT), material="wall"
    )

    # Interior walls with their doors.
    for i, x in enumerate(WALL_X):
        doors = [c for (kind, pos, c) in DOORS.values() if kind == "x" and pos == x]
        _wall_along_y(b, f"wall_x{i}", x, 0.0, WIDTH, INNER_WALL, doors)
    h = INNER_WALL / 2.0
    left_doors = [c for (kind, pos, c) in DOORS.values() if kind == "y" and c < WALL_X[0]]
    right_doors = [c for (kind, pos, c) in DOORS.values() if kind == "y" and c > WALL_X[1]]
    _wall_along_x(b, "wall_y_left", WALL_Y, 0.0, WALL_X[0] - h, INNER_WALL, left_doors)
    _wall_along_x(b, "wall_y_right", WALL_Y, WALL_X[1] + h, LENGTH, INNER_WALL, right_doors)

    for name, (kind, lo, hi, height) in FURNITURE.items():
        _furniture(b, name, kind, lo, hi, height)
    return b.to_string()


def main() -> None:
    (HERE / "apartment.urdf").write_text(build())


if __name__ == "__main__":
    main()
