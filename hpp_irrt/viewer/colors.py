"""Colour maps for labels (no matplotlib needed): values in, RGB in [0, 1] out."""

from __future__ import annotations

import numpy as np

# Samples of matplotlib's "viridis" (public domain), from dark blue to yellow.
_VIRIDIS = np.array(
    [
        [0.267, 0.005, 0.329],
        [0.283, 0.141, 0.458],
        [0.254, 0.265, 0.530],
        [0.207, 0.372, 0.553],
        [0.164, 0.471, 0.558],
        [0.128, 0.567, 0.551],
        [0.135, 0.659, 0.518],
        [0.267, 0.749, 0.441],
        [0.478, 0.821, 0.318],
        [0.741, 0.873, 0.150],
        [0.993, 0.906, 0.144],
    ]
)


def colormap(
    values: np.ndarray, vmin: float | None = None, vmax: float | None = None
) -> np.ndarray:
    """Viridis colours (N, 3) of ``values``; non-finite values are grey."""
    values = np.asarray(values, dtype=float)
    finite = np.isfinite(values)
    lo = np.min(values[finite]) if vmin is None and finite.any() else (vmin or 0.0)
    hi = np.max(values[finite]) if vmax is None and finite.any() else (vmax or 1.0)
    u = np.clip((values - lo) / (hi - lo if hi > lo else 1.0), 0.0, 1.0)
    x = np.where(finite, u, 0.0) * (len(_VIRIDIS) - 1)
    i = np.minimum(x.astype(int), len(_VIRIDIS) - 2)
    f = (x - i)[:, None]
    rgb = (1 - f) * _VIRIDIS[i] + f * _VIRIDIS[i + 1]
    rgb[~finite] = 0.6
    return rgb
