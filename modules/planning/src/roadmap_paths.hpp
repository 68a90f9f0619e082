#pragma once
/// @file Waypoint paths under the roadmap's motion model (robot.hpp): the exact validity check of
/// Roadmap::pathValid(), the greedy duration pass of Roadmap::simplify(), and the OMPL
/// simplification (roadmap_ompl.cpp). Private to modules/planning/src.
#include "csqmi/planning/robot.hpp"
#include "roadmap_context.hpp"

namespace csqmi::planning::roadmap_detail {

/// Moves `cur` (its yaw: the heading it has when it leaves) to waypoint `b` under the motion
/// model; false when that motion collides.
bool advance(const RoadmapContext& ctx, const ValidityOracle& oracle, RobotPose& cur,
             const RobotPose& b);

/// The pose the robot has when it leaves wp[j] (pathDuration's heading rule).
[[nodiscard]] RobotPose leavingPose(const RoadmapContext& ctx, const Waypoints& wp, size_t j);

/// Roadmap::pathValid(): every segment with the heading the robot has when it starts it, the
/// final turn to the last waypoint's yaw, and the start pose.
[[nodiscard]] bool pathValid(const RoadmapContext& ctx, const ValidityOracle& oracle,
                             const Waypoints& wp);

/// Deterministic greedy pass on the duration itself (turns included): drop a waypoint when the
/// path without it is faster and its changed motions are valid.
[[nodiscard]] Waypoints dropVertices(const RoadmapContext& ctx, const ValidityOracle& oracle,
                                     Waypoints wp);

/// Roadmap::simplify(): OMPL's PathSimplifier (seeded), then dropVertices(); implemented in
/// roadmap_ompl.cpp.
[[nodiscard]] Waypoints simplifyPath(const RoadmapContext& ctx, const ValidityOracle& oracle,
                                     const Waypoints& path);

}  // namespace csqmi::planning::roadmap_detail
