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


#: The robot (or character) shown by the viewers: a saturated magenta found nowhere else in
#: the scenes, the trees (viridis) or the paths, so that the robot stands out at t = 0.
ROBOT_RGBA = (0.91, 0.16, 0.55, 1.0)

#: Obstacles are drawn lighter and a little transparent (blend towards white by
#: ``SCENE_LIGHTEN``, opacity ``SCENE_OPACITY``) so that the robot inside them stays visible.
SCENE_LIGHTEN = 0.35
SCENE_OPACITY = 0.55


def scene_rgba(rgba: np.ndarray | tuple[float, ...]) -> tuple[float, float, float, float]:
    """The colour of an obstacle whose own colour is ``rgba``: lighter, translucent."""
    rgb = np.asarray(rgba, dtype=float)[:3]
    rgb = (1.0 - SCENE_LIGHTEN) * rgb + SCENE_LIGHTEN
    alpha = min(float(np.asarray(rgba, dtype=float)[3]), SCENE_OPACITY)
    return (float(rgb[0]), float(rgb[1]), float(rgb[2]), alpha)


def css(color: int | tuple[float, ...] | np.ndarray) -> str:
    """CSS ``#rrggbb`` of a meshcat colour (0xRRGGBB int) or an RGB(A) tuple in [0, 1]
    (truncated to 8 bits as Pinocchio's ``MeshcatVisualizer`` does, so that both agree)."""
    if isinstance(color, int | np.integer):
        return f"#{int(color):06x}"
    r, g, b = (int(255 * float(np.clip(c, 0.0, 1.0))) for c in list(color)[:3])
    return f"#{r:02x}{g:02x}{b:02x}"


def hex_int(rgb: tuple[float, ...] | np.ndarray) -> int:
    """meshcat's 0xRRGGBB of an RGB(A) tuple in [0, 1]."""
    return int(css(rgb)[1:], 16)


def colormap_css(samples: int = 6) -> tuple[str, ...]:
    """CSS colours of ``samples`` evenly spaced points of :func:`colormap`, low to high."""
    return tuple(css(c) for c in colormap(np.linspace(0.0, 1.0, samples), 0.0, 1.0))
