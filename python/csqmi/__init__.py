"""csqmi: information-theoretic mapping and exploration (Charrow et al., ICRA 2015) from Python.

Units are in the keyword names (metres ``_m``, seconds ``_s``, radians ``yaw``, nats, bits). A
pose or start is the sensor's position in the world (metres, z up) and its heading (radians),
exactly as ``--pose`` of the ``csqmi`` command line. See docs/python.md.
"""
from ._csqmi import (
    OccupancyMap,
    PlanResult,
    RunResult,
    World,
    beam_information,
    explore,
    load_map,
    map_sequence,
    plan,
    pose_information,
)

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
