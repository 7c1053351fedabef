"""meshcat viewers: the planning view (scene, robot, tree, paths, forces, replays) and,
in :mod:`.character`, the whole-body walking animation of the human model."""

from .planning_viewer import PlanningViewer
from .server import close_server, shared_visualizer

__all__ = ["PlanningViewer", "close_server", "shared_visualizer"]
