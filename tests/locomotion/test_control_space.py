"""Interpolation weights in (v, ω, v_l) and a pluggable, scattered sample source."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from hpp_irrt.locomotion import (
    GaitLibrary,
    LocomotionController,
    LocomotionLimits,
    ProceduralGait,
    animate,
    load_or_build,
    stance_slip,
)
from hpp_irrt.locomotion.control_space import GridInterpolator, ScatteredInterpolator
from hpp_irrt.locomotion.gait_library import build_procedural_sample
from hpp_irrt.locomotion.ik import LegIK


def test_grid_weights(library):
    interp = library.interpolator
    assert isinstance(interp, GridInterpolator)
    idx, w, clamped = interp.weights(library.controls)
    assert not clamped.any()
    # At a sample's control, all the weight is on that sample.
    best = idx[np.arange(len(idx)), np.argmax(w, axis=1)]
    assert np.array_equal(best, np.arange(len(library.controls)))
    assert np.allclose(w.max(axis=1), 1.0)
    rng = np.random.default_rng(0)
    c = rng.uniform(library.controls.min(0), library.controls.max(0), size=(200, 3))
    idx, w, clamped = interp.weights(c)
    assert np.all(w >= -1e-12) and np.allclose(w.sum(axis=1), 1.0) and not clamped.any()
    # Trilinear weights reproduce the control itself (linear precision).
    assert np.allclose(np.einsum("fk,fkd->fd", w, library.controls[idx]), c)


def test_grid_clamps_outside(library):
    idx, w, clamped = library.interpolator.weights(np.array([[2.5, 0.0, 0.0], [1.0, 0.0, 0.0]]))
    assert clamped.tolist() == [True, False]
    assert np.allclose(np.einsum("k,kd->d", w[0], library.controls[idx[0]]), [1.5, 0.0, 0.0])


def test_scattered_weights():
    rng = np.random.default_rng(1)
    pts = rng.uniform(-1, 1, size=(30, 3))
    interp = ScatteredInterpolator(pts)
    idx, w, clamped = interp.weights(pts[:5])
    assert not clamped.any()
    assert np.allclose(np.einsum("fk,fkd->fd", w, pts[idx]), pts[:5])
    idx, w, clamped = interp.weights(np.array([[5.0, 5.0, 5.0]]))
    assert clamped[0] and w[0, 0] == 1.0
    assert idx[0, 0] == np.argmin(np.linalg.norm(pts - 5.0, axis=1))


@dataclass(frozen=True)
class ScatteredSource:
    """A sample source off any grid, as motion-capture clips would be."""

    name: str = "scattered-test"
    controls: tuple = (
        (0.0, 0.0, 0.0), (1.2, 0.0, 0.0), (0.6, 0.8, 0.0), (0.6, -0.8, 0.0),
        (0.6, 0.0, 0.3), (0.6, 0.0, -0.3), (1.2, 0.5, 0.2), (0.3, -0.3, -0.2),
    )  # fmt: skip

    def fingerprint(self) -> str:
        return repr(self.controls)

    def samples(self, human):
        gait, ik = ProceduralGait(human), LegIK(human)
        return [build_procedural_sample(human, gait, ik, np.array(c), 32) for c in self.controls]

    def limits(self) -> LocomotionLimits:
        return LocomotionLimits(
            forward_speed=1.0, backward_speed=0.0, lateral_speed=0.1, angular_speed=0.3
        )


def test_pluggable_scattered_source(human, tmp_path):
    lib = load_or_build(ScatteredSource(), human=human, cache=tmp_path / "scattered.npz")
    assert isinstance(lib.interpolator, ScatteredInterpolator)
    assert lib.source == "scattered-test" and lib.limits.forward_speed == 1.0
    assert isinstance(
        GaitLibrary.load(tmp_path / "scattered.npz").interpolator, ScatteredInterpolator
    )
    ctrl = LocomotionController(lib, human)
    u = np.linspace(0, 1, 20)
    anim = animate(np.column_stack([3 * u, 0.5 * u**2, 0.3 * u]), controller=ctrl)
    assert max(s.slip for s in stance_slip(human, anim.configurations, anim.contacts)) < 0.01
    assert anim.controls[:, 0].max() <= 1.0 + 1e-3  # the source's limits were used


@pytest.mark.parametrize(
    "bad", [np.zeros((4, 3)), np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0.0]])]
)
def test_degenerate_scattered_samples(bad):
    from hpp_irrt.locomotion import GaitLibraryError

    with pytest.raises(GaitLibraryError, match="triangulate"):
        ScatteredInterpolator(bad)
