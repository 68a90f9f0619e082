#pragma once
/// @file View poses of frontier clusters: Charrow et al. 2015, Sect. V ("a cluster is visible from
/// a pose if it is in the sensor's footprint and the probability that the ray reaches the cluster
/// is high ... we precompute sets of poses where clusters can be observed ... by repeatedly
/// sampling robot poses near it, and including those that can view the cluster. Storing these sets
/// in a lookup table ... significantly speeds up action generation").
///
/// Sampling: base positions on an annulus around the cluster's centroid (radii in
/// [min_distance_m, max_distance_m], biased to the cluster's free side), at the ground robot's base
/// height or, for an aerial robot, at a height within its altitude bounds; the heading points the
/// sensor at the centroid. A sample is kept when the body is collision-free there and the expected
/// number of cluster cells seen (sum over sampled cluster cells inside the footprint of the
/// probability that a ray from the sensor reaches them through the map, unknown cells counting as
/// p = 0.5) is at least min_visible_cells (or half the cluster, if smaller).
#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <vector>

#include "csqmi/information/sensor_model.hpp"
#include "csqmi/mapping/occupancy_map.hpp"
#include "csqmi/planning/collision.hpp"
#include "csqmi/planning/frontiers.hpp"
#include "csqmi/planning/robot.hpp"

namespace csqmi::planning {

struct ViewPoseConfig {
  double min_distance_m = 1.0;      ///< Annulus around the cluster centroid (base position).
  double max_distance_m = 3.0;      ///< Within the sensor's 4.5 m range with margin.
  size_t samples_per_cluster = 40;  ///< Candidates drawn per cluster and refresh.
  size_t poses_per_cluster = 2;     ///< Best poses kept (by expected visible cells).
  double min_visible_cells = 4.0;   ///< Expected cluster cells seen (see file comment).
  size_t max_cells_checked = 24;    ///< Cluster cells ray-tested per sample (evenly chosen).
  uint64_t seed = 1;
  void validate() const;
};

/// One view pose of a cluster.
struct ViewPose {
  RobotPose base;                 ///< Robot base pose.
  double expected_visible = 0.0;  ///< Expected cluster cells seen (scaled to the whole cluster).
  uint64_t cluster_id = 0;
};

/// What one refresh did.
struct ViewPoseStats {
  size_t clusters_sampled = 0;  ///< New clusters (or ones whose region changed) sampled.
  size_t clusters_kept = 0;     ///< Clusters whose poses were kept as they were.
  size_t samples = 0;           ///< Poses tried (their sensor point in a known-free cell).
  size_t rejected_unknown = 0;  ///< Draws redrawn: sensor point not in a known-free cell.
  size_t rejected_collision = 0;
  size_t rejected_visibility = 0;
  size_t clusters_without_pose = 0;
};

/// Lookup table cluster id -> view poses, refreshed only for new clusters, clusters without a
/// pose, and clusters whose neighbourhood changed (a changed block within sensor range).
class ViewPoseTable {
 public:
  ViewPoseTable(const RobotModel& robot, information::SensorModel sensor, ViewPoseConfig config);

  /// Brings the table up to date: drops poses of clusters that no longer exist, samples new
  /// clusters and those with a changed block (world AABBs in `changed`) within sensor range,
  /// and re-checks the collision of every kept pose. `checker` and `map` describe the current map.
  ViewPoseStats refresh(const mapping::OccupancyMap& map, const CollisionChecker& checker,
                        const FrontierTracker& frontiers,
                        const std::vector<Eigen::AlignedBox3d>& changed);

  /// Ground robot: the floor height (base z) at which poses are sampled. Throws InvalidArgument
  /// naming z_m when it is not finite (every sample would then fail the collision check, and the
  /// clusters would silently have no view pose).
  void setGroundHeight(double z_m);
  /// Poses of a cluster (empty when it has none or is unknown).
  [[nodiscard]] const std::vector<ViewPose>& poses(uint64_t cluster_id) const;
  [[nodiscard]] size_t numPoses() const;
  [[nodiscard]] const ViewPoseConfig& config() const { return config_; }

  /// Expected number of the given cells seen from `sensor` (unknown cells on the way count
  /// p = 0.5; cells outside the footprint or range count 0), and how many are in the footprint.
  /// 0 for no cells. Throws OutOfRange when the sensor is outside the map's key range.
  [[nodiscard]] double expectedVisible(const mapping::OccupancyMap& map, const SensorPose& sensor,
                                       const std::vector<mapping::VoxelKey>& cells,
                                       size_t* in_footprint = nullptr) const;

 private:
  std::vector<ViewPose> sample(const mapping::OccupancyMap& map, const CollisionChecker& checker,
                               const FrontierCluster& c, ViewPoseStats* stats) const;
  RobotModel robot_;
  information::SensorModel sensor_;
  ViewPoseConfig config_;
  double tan_half_h_ = 0.0, tan_half_v_ = 0.0;
  double ground_z_m_ = 0.0;
  std::map<uint64_t, std::vector<ViewPose>> table_;
  std::map<uint64_t, Eigen::AlignedBox3d> regions_;
  mutable std::map<uint64_t, uint64_t> attempts_;  // sampling attempts per cluster (seeds)
};

}  // namespace csqmi::planning
