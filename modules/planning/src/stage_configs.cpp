#include "stage_configs.hpp"

#include <algorithm>
#include <limits>

#include "csqmi/internal/threads.hpp"

namespace csqmi::planning {

FrontierConfig frontierStageConfig(const PlannerConfig& c, const RobotPose& current) {
  FrontierConfig fc = c.frontiers;
  if (!fc.bounded() && !c.box.isEmpty()) fc.box = c.box;
  if (c.robot.kind != RobotKind::kGround || !c.limit_frontiers_to_sensing) return fc;
  const double inf = std::numeric_limits<double>::infinity();
  if (!fc.bounded()) {
    fc.box = Eigen::AlignedBox3d(Eigen::Vector3d::Constant(-inf), Eigen::Vector3d::Constant(inf));
  }
  const double reach_m = std::min(c.sensor.beam.z_max_m, c.view_poses.max_distance_m);
  fc.box.max().z() =
      std::min(fc.box.max().z(), sensingCeilingM(c.robot, c.sensor, current.z, reach_m));
  fc.box.min().z() = std::max(fc.box.min().z(), current.z - c.frontier_floor_margin_m);
  fc.box.min().z() = std::min(fc.box.min().z(), fc.box.max().z());
  return fc;
}

ViewPoseConfig viewPoseStageConfig(const PlannerConfig& c) {
  ViewPoseConfig vc = c.view_poses;
  vc.seed = c.seed * 1000003ull + 17;
  return vc;
}

RoadmapConfig roadmapStageConfig(const PlannerConfig& c, const mapping::OccupancyMap& map,
                                 const RobotPose& current) {
  RoadmapConfig rc = c.roadmap;
  rc.seed = c.seed * 7919ull + 3;
  rc.num_threads = std::min(256u, resolvedThreads(c.num_threads));  // RoadmapConfig's cap
  Eigen::AlignedBox3d bounds = c.box;
  if (bounds.isEmpty()) {
    const double res = map.resolution();
    mapping::VoxelKey lo, hi;
    if (map.knownBounds(&lo, &hi)) {
      bounds = Eigen::AlignedBox3d(mapping::keyToMinCorner(lo, res),
                                   mapping::keyToMinCorner(hi, res) + Eigen::Vector3d::Constant(res));
    } else {
      bounds = Eigen::AlignedBox3d(current.position(), current.position());
    }
    bounds.min() -= Eigen::Vector3d::Constant(1.0);
    bounds.max() += Eigen::Vector3d::Constant(1.0);
  }
  if (c.robot.kind == RobotKind::kAerial) {
    bounds.min().z() = std::max(bounds.min().z(), c.robot.min_altitude_m);
    bounds.max().z() = std::min(bounds.max().z(), c.robot.max_altitude_m);
  }
  rc.bounds = bounds;
  rc.ground_z_m = current.z;
  return rc;
}

HeightBand baseHeightBand(const RobotModel& robot, const RobotPose& current) {
  if (robot.kind == RobotKind::kGround) {
    return {current.z + robot.body.clearance_m, current.z + robot.body.height_m};
  }
  return {robot.min_altitude_m, robot.max_altitude_m};
}

unsigned resolvedThreads(unsigned num_threads) { return internal::resolveThreads(num_threads); }

}  // namespace csqmi::planning
