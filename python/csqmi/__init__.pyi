from ._csqmi import OccupancyMap as OccupancyMap
from ._csqmi import PlanResult as PlanResult
from ._csqmi import RunResult as RunResult
from ._csqmi import World as World
from ._csqmi import beam_information as beam_information
from ._csqmi import explore as explore
from ._csqmi import load_map as load_map
from ._csqmi import map_sequence as map_sequence
from ._csqmi import plan as plan
from ._csqmi import pose_information as pose_information

__all__ = [
    "OccupancyMap",
    "PlanResult",
    "RunResult",
    "World",
    "beam_information",
    "explore",
    "load_map",
    "map_sequence",
    "plan",
    "pose_information",
]
