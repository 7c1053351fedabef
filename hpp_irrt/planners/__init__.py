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

PLANNERS: dict[str, type[Planner]] = {
    "rrt": RRT,
    "rrtconnect": RRTConnect,
    "irrt": IRRT,
    "birrt": BiIRRT,
    "target-irrt": TargetIRRT,
}

__all__ = [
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
