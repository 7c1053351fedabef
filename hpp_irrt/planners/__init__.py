"""Planners: one class per module, each with an interruptible ``step()``.

``Planner`` (:mod:`.base`) gives ``start_solve / step / finish_solve`` (HPP) and ``solve``
bounded by termination conditions (OMPL). :mod:`.extension` holds the classical
extension shared by all RRT variants.
"""

from .base import Planner, PlannerStats, Solution
from .birrt import BiIRRT, BiIRRTOptions
from .extension import Extension
from .irrt import IRRT, IRRTOptions
from .rrt import RRT, RRTOptions
from .rrt_connect import RRTConnect, RRTConnectOptions
from .target_irrt import TargetIRRT, TargetIRRTOptions

#: Planners a user guides (sessions, replays): by name, and by the type of their options.
INTERACTIVE_PLANNERS: dict[str, type[Planner]] = {"irrt": IRRT, "birrt": BiIRRT}


def interactive_planner(options) -> type[Planner]:
    """The interactive planner whose options ``options`` are (IRRT or the bidirectional)."""
    return BiIRRT if isinstance(options, BiIRRTOptions) else IRRT


PLANNERS: dict[str, type[Planner]] = {
    "rrt": RRT,
    "rrtconnect": RRTConnect,
    "irrt": IRRT,
    "birrt": BiIRRT,
    "target-irrt": TargetIRRT,
}

__all__ = [
    "INTERACTIVE_PLANNERS",
    "interactive_planner",
    "BiIRRT",
    "BiIRRTOptions",
    "IRRT",
    "IRRTOptions",
    "PLANNERS",
    "RRT",
    "Extension",
    "Planner",
    "PlannerStats",
    "RRTConnect",
    "RRTConnectOptions",
    "RRTOptions",
    "Solution",
    "TargetIRRT",
    "TargetIRRTOptions",
]
