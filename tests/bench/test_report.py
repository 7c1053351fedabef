import dataclasses

from hpp_irrt.bench.recheck import COLLIDES
from hpp_irrt.bench.report import _recheck_section
from tests.bench.conftest import make_result


def test_deepest_penetration_in_the_problems_unit_relative_to_its_resolution():
    """Problems come in different units: the deepest penetration is the one deepest relative
    to its problem's resolution, given in that problem's unit (not converted to mm)."""
    metres = dataclasses.replace(
        make_result("hole", "ompl:RRT", 0, True),
        recheck=COLLIDES,
        recheck_depth=0.004,
        resolution=0.01,
    )
    centimetres = dataclasses.replace(
        make_result("hole_x100", "ompl:RRT", 1, True),
        recheck=COLLIDES,
        recheck_depth=0.2,
        resolution=1.0,
    )
    results = [metres, centimetres]
    text = "\n".join(_recheck_section(results, {}, ["hole", "hole_x100"], ["ompl:RRT"]))
    row = next(line for line in text.splitlines() if line.startswith("| ompl:RRT"))
    assert "0.004 (hole, 0.4× resolution)" in row
    assert "hole, hole_x100" in row
    assert "mm" not in text
