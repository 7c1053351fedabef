"""The whole-body walking animation: frames, times and configurations of the character.

An :class:`Animation` is what ANIMATE returns: ``F`` frames at ``times`` (s, ``1/fps``
apart), the ``human`` model's configurations ``(F, 43)`` (free-flyer root = world pose of
the pelvis, then the 36 revolute joints), the root pose ``(x, y, θ)`` and body-frame
controls ``(v, ω, v_l)`` at each frame, the gait phase, the foot contacts and the list of
footsteps (where and when each stance foot stood on the floor).

Between frames, :meth:`Animation.configuration` interpolates on the configuration space
(``pin.interpolate``: SE(3) geodesic for the root, linear for the joints).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

if TYPE_CHECKING:  # pragma: no cover
    import meshcat

    from .human import HumanModel


@dataclass(frozen=True)
class Footstep:
    """A stance of foot ``foot`` (0 left, 1 right): flat-foot ankle position ``(x, y)`` (m)
    and heading ``yaw`` (rad) on the floor, from ``start`` to ``end`` (s)."""

    foot: int
    x: float
    y: float
    yaw: float
    start: float
    end: float


@dataclass
class Animation:
    """A walking animation of the ``human`` model (see the module docstring)."""

    times: np.ndarray  # (F,) s
    configurations: np.ndarray  # (F, nq)
    root: np.ndarray  # (F, 3) x, y (m), θ (rad, unwrapped)
    controls: np.ndarray  # (F, 3) v (m/s), ω (rad/s), v_l (m/s)
    phase: np.ndarray  # (F,) gait phase (cycles)
    contacts: np.ndarray  # (F, 2) bool, left and right foot in stance
    footsteps: list[Footstep]
    fps: float
    motion_duration: float  # s of root motion; the rest is the final settling step
    root_path: np.ndarray | None = None  # (N, 3) the geometric root path followed
    compute_time: float = 0.0  # s spent in the controller
    trajectory_time: float = 0.0  # s spent in PATH_TO_TRAJ (when made by ``animate``)
    human: HumanModel | None = field(default=None, repr=False, compare=False)

    @property
    def frames(self) -> int:
        return int(self.times.size)

    @property
    def duration(self) -> float:
        return float(self.times[-1] - self.times[0]) if self.times.size else 0.0

    def configuration(self, t: float) -> np.ndarray:
        """The configuration at time ``t`` (s), interpolated between frames on the Lie group."""
        if self.human is None:
            raise ValueError("this Animation has no human model attached")
        t = float(np.clip(t, self.times[0], self.times[-1]))
        k = int(np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, self.frames - 2))
        dt = self.times[k + 1] - self.times[k]
        u = 0.0 if dt <= 0 else (t - self.times[k]) / dt
        return pin.interpolate(
            self.human.model, self.configurations[k], self.configurations[k + 1], float(u)
        )

    def save_html(
        self,
        path: str | Path,
        scene_urdfs: tuple[str | Path, ...] | list[str | Path] = (),
        viewer: meshcat.Visualizer | None = None,
        autoplay: bool = True,
    ) -> Path:
        """Write a standalone HTML replay (meshcat, play/scrub controls, legend) of this
        animation, with the obstacles of ``scene_urdfs``; it starts playing on load unless
        ``autoplay`` is False. Uses ``viewer`` if given, else a private meshcat server that
        is shut down afterwards."""
        # imported on use (meshcat is needed only here); the viewer imports no locomotion
        from ..viewer.character import CharacterViewer
        from .human import HumanModel

        human = self.human if self.human is not None else HumanModel()
        with CharacterViewer(viewer, human=human) as cv:
            for urdf in scene_urdfs:
                cv.show_scene(urdf)
            cv.load_animation(self)
            return cv.save_html(path, autoplay=autoplay)
