"""meshcat viewers: the planning view (scene, robot, tree, paths, forces, replays) and,
in :mod:`.character`, the whole-body walking animation of the human model. Both write
standalone HTML replays with a legend, a framing camera and autoplay (:mod:`.page`).

The viewers import the stages below them (problem, tree, path); nothing here imports
:mod:`hpp_irrt.locomotion` (which uses the character viewer to save its replays)."""

from .character import CharacterViewer, CharacterViewerOptions
from .planning_viewer import PlanningViewer
from .server import close_server, shared_visualizer

__all__ = [
    "CharacterViewer",
    "CharacterViewerOptions",
    "PlanningViewer",
    "close_server",
    "shared_visualizer",
]
