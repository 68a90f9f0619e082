#pragma once
/// @file Each stage's configuration section as the planner derives it from PlannerConfig and the
/// first step's pose: the settings a stage gets are its own section of PlannerConfig plus what
/// only the planner knows (the robot's floor height, the exploration box, derived seeds, the
/// thread count).
#include "change_tracker.hpp"
#include "csqmi/mapping/occupancy_map.hpp"
#include "csqmi/planning/planner.hpp"

namespace csqmi::planning {

/// The frontier search box: the exploration box and, for a ground robot, no higher than its
/// sensor can look (sensingCeilingM over the view poses' reach) and no lower than
/// frontier_floor_margin_m below its floor (the current z).
[[nodiscard]] FrontierConfig frontierStageConfig(const PlannerConfig& c, const RobotPose& current);

/// The view-pose table's section with its derived seed.
[[nodiscard]] ViewPoseConfig viewPoseStageConfig(const PlannerConfig& c);

/// The roadmap's section with its derived seed, the planner's thread count, the floor height and
/// the sampling bounds: the exploration box, or (when none is given) the map's known bounds grown
/// by 1 m, cut to an aerial robot's altitude bounds.
[[nodiscard]] RoadmapConfig roadmapStageConfig(const PlannerConfig& c,
                                               const mapping::OccupancyMap& map,
                                               const RobotPose& current);

/// The z band a robot's base body can occupy (ground: clearance to height above the floor;
/// aerial: the altitude bounds).
[[nodiscard]] HeightBand baseHeightBand(const RobotModel& robot, const RobotPose& current);

/// A thread count with the project's one meaning: 0 = every core the process may use
/// (omp_get_max_threads()), N = N.
[[nodiscard]] unsigned resolvedThreads(unsigned num_threads);

}  // namespace csqmi::planning
