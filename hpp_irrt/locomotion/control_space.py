"""Interpolation weights in the control space ``c = (v, ω, v_l)``.

The controller blends gait samples with convex weights ``w_i(c) ≥ 0, Σ w_i = 1`` so that
blended joint angles stay inside the joint limits (a convex combination of values inside an
interval stays inside it) and a control equal to a sample's reproduces that sample.

* :class:`GridInterpolator` — samples on a regular (tensor) grid ``V × Ω × V_l``: trilinear
  weights over the 8 corners of the grid cell, ``w = Π_k ((1 − t_k) or t_k)`` with
  ``t_k = (c_k − a_k,i)/(a_k,i+1 − a_k,i)``. This is the library's default.
* :class:`ScatteredInterpolator` — samples anywhere (e.g. motion-capture clips): barycentric
  weights in the Delaunay tetrahedron (scipy) containing ``c``, in coordinates normalised by
  each axis' range.

Controls outside the samples' range are clamped: to the grid's box, or to the nearest
sample outside the convex hull — never extrapolated. ``weights`` reports which were clamped.
"""

from __future__ import annotations

import numpy as np

from .errors import GaitLibraryError


class GridInterpolator:
    """Trilinear weights over samples placed on a full tensor grid."""

    def __init__(self, controls: np.ndarray) -> None:
        controls = np.asarray(controls, dtype=float)
        self.axes = [np.unique(np.round(controls[:, k], 9)) for k in range(3)]
        shape = tuple(a.size for a in self.axes)
        if int(np.prod(shape)) != controls.shape[0]:
            raise GaitLibraryError(
                f"{controls.shape[0]} samples do not form a full grid of shape {shape}"
            )
        self.table = -np.ones(shape, dtype=int)
        for i, c in enumerate(controls):
            key = tuple(
                int(np.searchsorted(a, round(x, 9))) for a, x in zip(self.axes, c, strict=True)
            )
            if self.table[key] >= 0:
                raise GaitLibraryError(f"two samples share the control {c.tolist()}")
            self.table[key] = i
        self.lower = np.array([a[0] for a in self.axes])
        self.upper = np.array([a[-1] for a in self.axes])

    @staticmethod
    def is_grid(controls: np.ndarray) -> bool:
        controls = np.asarray(controls, dtype=float)
        axes = [np.unique(np.round(controls[:, k], 9)) for k in range(3)]
        if int(np.prod([a.size for a in axes])) != controls.shape[0]:
            return False
        return np.unique(np.round(controls, 9), axis=0).shape[0] == controls.shape[0]

    def weights(self, c: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(indices (F, 8), weights (F, 8), clamped (F,) bool)`` for controls ``(F, 3)``."""
        c = np.atleast_2d(np.asarray(c, dtype=float))
        clipped = np.clip(c, self.lower, self.upper)
        clamped = np.any(np.abs(clipped - c) > 1e-9, axis=1)
        lo_idx, frac = [], []
        for k, a in enumerate(self.axes):
            if a.size == 1:
                lo_idx.append(np.zeros(c.shape[0], dtype=int))
                frac.append(np.zeros(c.shape[0]))
                continue
            i = np.clip(np.searchsorted(a, clipped[:, k], side="right") - 1, 0, a.size - 2)
            lo_idx.append(i)
            frac.append((clipped[:, k] - a[i]) / (a[i + 1] - a[i]))
        idx = np.zeros((c.shape[0], 8), dtype=int)
        w = np.ones((c.shape[0], 8))
        for corner in range(8):
            key = []
            for k in range(3):
                bit = (corner >> k) & 1
                step = bit if self.axes[k].size > 1 else 0
                key.append(lo_idx[k] + step)
                w[:, corner] *= frac[k] if bit else 1.0 - frac[k]
            idx[:, corner] = self.table[key[0], key[1], key[2]]
        return idx, w, clamped


class ScatteredInterpolator:
    """Barycentric weights over a Delaunay triangulation of scattered samples (scipy)."""

    def __init__(self, controls: np.ndarray) -> None:
        try:
            from scipy.spatial import Delaunay, QhullError
        except ImportError as exc:  # pragma: no cover - scipy comes with toppra
            raise GaitLibraryError("scattered gait samples need scipy (pip install scipy)") from exc
        self.controls = np.asarray(controls, dtype=float)
        self.lower = self.controls.min(axis=0)
        self.upper = self.controls.max(axis=0)
        self._scale = np.where(self.upper > self.lower, self.upper - self.lower, 1.0)
        pts = (self.controls - self.lower) / self._scale
        try:
            self.tri = Delaunay(pts)
        except QhullError as exc:
            raise GaitLibraryError(
                f"cannot triangulate {len(pts)} gait samples in (v, ω, v_l): {exc}"
            ) from exc
        self._pts = pts

    def weights(self, c: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(indices (F, 4), weights (F, 4), clamped (F,) bool)`` for controls ``(F, 3)``."""
        c = np.atleast_2d(np.asarray(c, dtype=float))
        x = (c - self.lower) / self._scale
        simplex = self.tri.find_simplex(x)
        idx = np.zeros((c.shape[0], 4), dtype=int)
        w = np.zeros((c.shape[0], 4))
        inside = simplex >= 0
        if inside.any():
            s = simplex[inside]
            tr = self.tri.transform[s]
            b = np.einsum("nij,nj->ni", tr[:, :3], x[inside] - tr[:, 3])
            w[inside, :3] = b
            w[inside, 3] = 1.0 - b.sum(axis=1)
            idx[inside] = self.tri.simplices[s]
            w[inside] = np.clip(w[inside], 0.0, None)
            w[inside] /= w[inside].sum(axis=1, keepdims=True)
        out = ~inside
        if out.any():
            d = np.linalg.norm(x[out, None, :] - self._pts[None], axis=2)
            idx[out, 0] = np.argmin(d, axis=1)
            w[out, 0] = 1.0
        return idx, w, out


def make_interpolator(controls: np.ndarray) -> GridInterpolator | ScatteredInterpolator:
    """A grid interpolator if the samples form a full tensor grid, else a scattered one."""
    if GridInterpolator.is_grid(controls):
        return GridInterpolator(controls)
    return ScatteredInterpolator(controls)
