"""meshcat viewers: the planning view (scene, robot, tree, paths, forces, replays) and,
in :mod:`.character`, the whole-body walking animation of the human model."""

from .planning_viewer import PlanningViewer
from .server import close_server, shared_visualizer


def __getattr__(name: str):
    # the character viewer needs the locomotion stack (TOPPRA): loaded on first use
    if name in ("CharacterViewer", "CharacterViewerOptions"):
        from . import character

        return getattr(character, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "CharacterViewer",
    "CharacterViewerOptions",
    "PlanningViewer",
    "close_server",
    "shared_visualizer",
]
