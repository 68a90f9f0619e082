#pragma once
/// @file Why a start is boxed in: the nearest collision-free body pose around it and what lies
/// between, for the reason of a plan that reached no view pose because nothing leaves the start.
#include <string>
#include <vector>

#include "csqmi/planning/collision.hpp"
#include "csqmi/planning/roadmap.hpp"

namespace csqmi::planning {

struct StartClearance {
  bool found = false;          ///< A collision-free body pose was found within the search radius.
  double distance_m = 0.0;     ///< Its distance from the start (horizontal).
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  size_t unknown_cells = 0;    ///< Distinct unknown cells the body hits on the straight way there.
  size_t occupied_cells = 0;   ///< Distinct occupied cells it hits on the way.
};

/// True when no roadmap path left the start: every goal failed with kStartInvalid or for want of
/// a collision-free motion from the start to the roadmap.
[[nodiscard]] bool startBoxedIn(const std::vector<TravelResult>& travel);

/// Searches rings around the start (every 0.05 m up to `radius_m`, 72 headings, the start's z
/// and yaw) for the nearest pose where the body is collision-free, then walks the straight line
/// to it in steps of half a cell and counts the distinct cells that block the body on the way.
[[nodiscard]] StartClearance findStartClearance(const CollisionChecker& checker,
                                                const mapping::OccupancyMap& map,
                                                const RobotPose& start, double radius_m = 3.0);

/// "the start is boxed in: the nearest collision-free body pose is 0.45 m away at (x, y, z),
/// past 12 unknown and 0 occupied cells" (or that none lies within the radius).
[[nodiscard]] std::string describeStartClearance(const StartClearance& c, double radius_m = 3.0);

}  // namespace csqmi::planning
