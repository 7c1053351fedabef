"""Make ``underbody_hard.urdf``: the rear underbody of the paper's hard silencer case.

Run ``python make_underbody_hard.py`` after changing the parameters below; it overwrites
``underbody_hard.urdf`` next to this script. The robot is the silencer of
``robots/silencer`` (canister 0.45 x 0.30 x 0.14 m, inlet and tailpipe, 1.17 m long); the
problem is ``scenes/problems/silencer_hard.toml``. Lengths in metres.

Frame: the car's, x forward, y left, z up, origin at the centre of the silencer's canister
in its mounted (start) pose, transversal (yaw pi/2: inlet on the right, tailpipe on the
left). The silencer is taken out BY THE TOP through the spare-wheel well, as in the paper:

* it hangs on two hanger rods (with their rubber isolators) that reach down past its end
  caps, under the heat shields of the floor pan, between the twist beam of the rear axle
  (in front) and the rear cross member (behind), 9.5 cm above the workshop floor (the car
  stands on its wheels: the silencer cannot be dropped);
* above it, the floor pan is the bottom of the spare-wheel well, cut open by a slot
  (SLOT_WIDTH x SLOT_LENGTH) narrower than the canister is wide and shorter than the
  silencer is long;
* the well is a deep tub (WELL_X x WELL_Y, WELL_DEPTH deep) up to the boot floor, so the
  silencer, once through the slot, still has to rise steeply in a shaft before it is out.

The way out (see ``[reference]`` in the problem): roll the silencer about its long axis
under the hanger rods' isolators, between the heat shields and the workshop floor, and
shift it right; thread the tailpipe end up into the slot; slide it up along its own axis,
steeply, the canister through the slot and up the well, the tailpipe end through the boot
floor's opening; lift it into the boot, turn it lengthwise and take it out by the
tailgate. The rear cross member reaches down closer to the workshop floor than the
canister is thick (``CROSS_MEMBER_FLOOR_GAP``): no way out backwards under the car. The
figures (clearances, planners' success) are in ``scenes/README.md``.
"""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent.parent))

from hpp_irrt.scene_generators import UrdfBuilder  # noqa: E402
from scenes.underbody.make_underbody import COLOURS as UNDERBODY_COLOURS  # noqa: E402
from scenes.underbody.make_underbody import chassis  # noqa: E402

# --- The silencer's envelope in its start pose (robots/silencer/make_silencer.py) -------
SILENCER_TOP = 0.084  # highest point (inlet end)
SILENCER_BOTTOM = -0.130  # lowest point (tailpipe tip)
SILENCER_FRONT = 0.17  # front-most x (inlet bend)
SILENCER_BACK = -0.15  # rear-most x (canister)
CANISTER_END = 0.225  # |y| of the canister's end caps

# --- Clearances and passages -------------------------------------------------------------
TOP_GAP = 0.036  # silencer top -> underside of the floor pan (the well's bottom)
GROUND_GAP = 0.095  # silencer bottom -> workshop floor
HEAT_SHIELD_GAP = 0.017  # heat shields -> top of the pipes
SLOT_WIDTH = 0.22  # cut-out in the well's bottom, along x
SLOT_LENGTH = 0.80  # along y
WELL_X = 0.44  # inside of the spare-wheel well, along x
WELL_Y = 0.96  # along y
WELL_DEPTH = 0.24  # well bottom (floor pan top) -> boot floor
TOP_SLOT_WIDTH = 0.245  # opening of the boot floor over the well, along x
TOP_SLOT_LENGTH = 0.90  # along y
TOP_SLOT_X = -0.06  # its centre: offset rearwards from the slot below
HANGER_GAP = 0.017  # hanger rods -> canister end caps, along y
HANGER_BOTTOM = -0.020  # z of the rubber isolators' undersides
AXLE_GAP = 0.060  # inlet bend -> rear face of the twist beam
CROSS_MEMBER_GAP = 0.090  # canister back -> front face of the rear cross member
# The rear cross member (with the tow-bar mounting) reaches down to this height above the
# workshop floor, less than the canister's 0.14 m: the silencer cannot slide out backwards
# under the car (with the original -0.03 m, 0.19 m above the floor, plain RRT did).
CROSS_MEMBER_FLOOR_GAP = 0.115

# Derived levels.
FLOOR_PAN_BOTTOM = SILENCER_TOP + TOP_GAP
FLOOR_PAN = 0.015  # sheet thickness (floor pan, well, boot floor)
GROUND_TOP = SILENCER_BOTTOM - GROUND_GAP
BOOT_FLOOR = FLOOR_PAN_BOTTOM + FLOOR_PAN + WELL_DEPTH  # underside of the boot floor

# The boot above the boot floor, closed by the parcel shelf; out by the tailgate aperture.
BOOT_FRONT = 0.40  # x of the rear seat back's face
BOOT_REAR = -0.82  # x of the tailgate aperture (the body's rear panel, inside face)
BOOT_HALF_WIDTH = 0.62  # side trims, |y|
BOOT_HEIGHT = 0.62  # boot floor -> parcel shelf
ARCH_Y, ARCH_X, ARCH_HEIGHT = 0.50, (0.0, 0.40), 0.22  # wheel-arch housings in the boot
APERTURE_HALF_WIDTH = 0.52  # tailgate aperture, |y|
APERTURE_SILL = 0.10  # loading sill above the boot floor
APERTURE_TOP = 0.60  # top of the aperture above the boot floor

# --- Car layout (less critical) -----------------------------------------------------------
BODY_X = (-1.00, 1.10)  # floor pan extent along x
BODY_HALF_WIDTH = 0.84
SILL_BOTTOM = -0.05
RAIL_Y = (0.635, 0.74)  # chassis rails, |y|
WHEEL_X, WHEEL_RADIUS, WHEEL_WIDTH, WHEEL_INNER_Y = 0.30, 0.31, 0.20, 0.775

#: the underbody's colours, and the spare-wheel well's (translucent, to see the silencer)
COLOURS = {**UNDERBODY_COLOURS, "well": (0.45, 0.50, 0.58, 0.45)}


def _frame(b: UrdfBuilder, name: str, inner, outer, z0: float, z1: float, material: str) -> None:
    """Four boxes between the rectangles ``inner`` and ``outer`` ((x0, x1), (y0, y1))."""
    (ix0, ix1), (iy0, iy1) = inner
    (ox0, ox1), (oy0, oy1) = outer
    b.box_between(f"{name}_front", (ix1, oy0, z0), (ox1, oy1, z1), material=material)
    b.box_between(f"{name}_rear", (ox0, oy0, z0), (ix0, oy1, z1), material=material)
    b.box_between(f"{name}_left", (ix0, iy1, z0), (ix1, oy1, z1), material=material)
    b.box_between(f"{name}_right", (ix0, oy0, z0), (ix1, iy0, z1), material=material)


def _well(b: UrdfBuilder) -> None:
    """Floor pan (the well's bottom) with its slot, the well's walls, the boot floor."""
    z0 = FLOOR_PAN_BOTTOM
    z1 = z0 + FLOOR_PAN
    slot = ((-SLOT_WIDTH / 2.0, SLOT_WIDTH / 2.0), (-SLOT_LENGTH / 2.0, SLOT_LENGTH / 2.0))
    well = ((-WELL_X / 2.0, WELL_X / 2.0), (-WELL_Y / 2.0, WELL_Y / 2.0))
    body = (BODY_X, (-BODY_HALF_WIDTH, BODY_HALF_WIDTH))
    _frame(b, "well_bottom", slot, body, z0, z1, "floor_pan")
    rim = 0.03  # the cut edge of the slot, turned up
    (sx0, sx1), (sy0, sy1) = slot
    b.box_between("slot_rim_front", (sx1, sy0, z1), (sx1 + rim, sy1, z1 + rim), material="body")
    b.box_between("slot_rim_rear", (sx0 - rim, sy0, z1), (sx0, sy1, z1 + rim), material="body")
    walls = (
        (well[0][0] - FLOOR_PAN, well[0][1] + FLOOR_PAN),
        (well[1][0] - FLOOR_PAN, well[1][1] + FLOOR_PAN),
    )
    _frame(b, "well_wall", well, walls, z1, BOOT_FLOOR, "well")
    top = (
        (TOP_SLOT_X - TOP_SLOT_WIDTH / 2.0, TOP_SLOT_X + TOP_SLOT_WIDTH / 2.0),
        (-TOP_SLOT_LENGTH / 2.0, TOP_SLOT_LENGTH / 2.0),
    )
    _frame(b, "boot_floor", top, body, BOOT_FLOOR, BOOT_FLOOR + FLOOR_PAN, "floor_pan")


def _hangers(b: UrdfBuilder) -> None:
    """Heat shields under the floor pan, and the two hanger rods with their isolators."""
    shield_bottom = SILENCER_TOP + HEAT_SHIELD_GAP
    for side, (y0, y1) in (
        ("left", (SLOT_LENGTH / 2.0 + 0.01, 0.62)),
        ("right", (-0.62, -SLOT_LENGTH / 2.0 - 0.01)),
    ):
        b.box_between(
            f"heat_shield_{side}",
            (-0.22, y0, shield_bottom),
            (0.20, y1, FLOOR_PAN_BOTTOM),
            material="shield",
        )
    rod_radius, isolator = 0.006, (0.03, 0.03, 0.04)
    for side, x, sign in (("left", 0.08, 1.0), ("right", -0.08, -1.0)):
        y = sign * (CANISTER_END + HANGER_GAP + isolator[1] / 2.0)
        top = shield_bottom
        bottom = HANGER_BOTTOM + isolator[2]
        b.cylinder(
            f"hanger_rod_{side}",
            radius=rod_radius,
            length=top - bottom,
            xyz=(x, y, (top + bottom) / 2.0),
            material="chassis",
        )
        b.box(
            f"hanger_isolator_{side}",
            size=isolator,
            xyz=(x, y, HANGER_BOTTOM + isolator[2] / 2.0),
            material="rubber",
        )


def _boot(b: UrdfBuilder) -> None:
    """Seat back, side trims, wheel arches, parcel shelf, rear panel with the aperture."""
    z0 = BOOT_FLOOR + FLOOR_PAN  # top of the boot floor
    z1 = z0 + BOOT_HEIGHT
    x0, x1, w, t = BOOT_REAR, BOOT_FRONT, BOOT_HALF_WIDTH, 0.03
    b.box_between("rear_seat_back", (x1, -w - t, z0), (x1 + 0.10, w + t, z1), material="body")
    b.box_between(
        "parcel_shelf", (x0 - t, -w - t, z1), (x1 + 0.10, w + t, z1 + 0.02), material="body"
    )
    for side, sign in (("left", 1.0), ("right", -1.0)):
        ya, yb = sorted((sign * w, sign * (w + t)))
        b.box_between(f"boot_trim_{side}", (x0 - t, ya, z0), (x1, yb, z1), material="body")
        ya, yb = sorted((sign * ARCH_Y, sign * w))
        b.box_between(
            f"wheel_arch_{side}",
            (ARCH_X[0], ya, z0),
            (ARCH_X[1], yb, z0 + ARCH_HEIGHT),
            material="body",
        )
    # The rear panel around the tailgate aperture.
    a, s0, s1 = APERTURE_HALF_WIDTH, z0 + APERTURE_SILL, z0 + APERTURE_TOP
    b.box_between("rear_panel_sill", (x0 - t, -w - t, z0), (x0, w + t, s0), material="body")
    b.box_between("rear_panel_top", (x0 - t, -w - t, s1), (x0, w + t, z1), material="body")
    b.box_between("rear_pillar_left", (x0 - t, a, s0), (x0, w + t, s1), material="body")
    b.box_between("rear_pillar_right", (x0 - t, -w - t, s0), (x0, -a, s1), material="body")


def _chassis(b: UrdfBuilder) -> None:
    """Sills, rails, rear cross member, rear axle, wheels, tank, tunnel, bumper, floor."""
    fx0, fx1 = BODY_X
    w, z0 = BODY_HALF_WIDTH, FLOOR_PAN_BOTTOM
    b.box_between(
        "ground", (-1.6, -1.3, GROUND_TOP - 0.04), (1.6, 1.3, GROUND_TOP), material="ground"
    )
    chassis(
        b,
        floor_x=BODY_X,
        half_width=w,
        sill=(SILL_BOTTOM, BOOT_FLOOR),
        rail_y=RAIL_Y,
        floor_pan_bottom=z0,
        ground_top=GROUND_TOP,
        cross_member_front=SILENCER_BACK - CROSS_MEMBER_GAP,
        cross_member_bottom=GROUND_TOP + CROSS_MEMBER_FLOOR_GAP,
        beam_back=SILENCER_FRONT + AXLE_GAP,
        arm_y=(0.655, 0.74),
        wheel=(WHEEL_X, WHEEL_RADIUS, WHEEL_WIDTH, WHEEL_INNER_Y),
    )
    b.box_between(
        "rear_bumper", (fx0 - 0.12, -0.85, 0.02), (fx0, 0.85, BOOT_FLOOR + 0.1), material="bumper"
    )
    b.box_between("bumper_beam", (fx0, -0.70, 0.04), (fx0 + 0.08, 0.70, z0), material="chassis")


def build() -> str:
    """The URDF text of the hard underbody."""
    b = UrdfBuilder(
        "underbody_hard",
        root_link="underbody_hard",
        comment=(
            "Car rear underbody around the rear silencer, with the spare-wheel well and the\n"
            "hanger rods: the paper's hard case. GENERATED by make_underbody_hard.py (next\n"
            "to this file): edit the script's parameters, not this file. Frame: x forward,\n"
            "y left, z up; origin at the silencer's start position. Slot in the well's "
            f"bottom {SLOT_WIDTH:g} x {SLOT_LENGTH:g} m;\nwell {WELL_X:g} x {WELL_Y:g} m, "
            f"{WELL_DEPTH:g} m deep; boot floor underside z = {BOOT_FLOOR:.3f}; workshop floor "
            f"z = {GROUND_TOP:.3f}."
        ),
    )
    for name, rgba in COLOURS.items():
        b.material(name, rgba)
    _well(b)
    _hangers(b)
    _boot(b)
    _chassis(b)
    return b.to_string()


def main() -> None:
    (HERE / "underbody_hard.urdf").write_text(build())


if __name__ == "__main__":
    main()
