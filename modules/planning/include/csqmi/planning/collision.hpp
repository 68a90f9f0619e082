#pragma once
/// @file Collision checking of the robot body against the voxel map (issue 6, item 5).
///
/// The map is the broadphase: the cells inside the body's bounding box are read from the map's
/// blocks, classified by a cheap exact test of the cell centre (centre inside the body: the cell
/// collides; centre farther from the body than the cell's half diagonal: it cannot), and the rest
/// (a thin shell around the body surface) are merged into boxes (runs along x, then equal runs
/// along y) and handed to FCL's narrowphase solver (fcl::detail::GJKSolver_libccd::shapeIntersect
/// on fcl::Box / Cylinder / Sphere / Capsule: box-box and sphere-box are closed form, cylinder-box
/// and capsule-box are MPR). Early exit at the first colliding cell. FCL's own octree counts
/// unknown space as free (FCL 0.7); here unknown cells are obstacles unless the
/// optimistic mode is asked for, and cells the robot has occupied (FreeVolume) never are.
/// For a vertical prism body (ground robots, aerial cylinder / box) the question per cell column
/// is 2D, so a column is decided once for all its cells.
///
/// Body placement (robot.hpp, RobotBody): every dimension inflated by margin_m on every side.
///  - ground: a vertical prism (box length x width yawed by the pose's yaw, or a cylinder) centred
///    on the base's x, y, spanning z in [base.z + clearance_m - margin_m, base.z + height_m +
///    margin_m];
///  - aerial: a sphere, a vertical cylinder (full height height_m) or a yawed box (length x width x
///    height_m) centred on the base position.
///
/// Tie rule: a cell collides when its cube and the inflated body overlap; touching is free (a body
/// whose bottom lies on the top face of the floor cells, clearance_m == margin_m, does not
/// collide). Overlaps shallower than kCollisionTieTolerance_m (1e-6 m) are numerical ties and may
/// be reported either way; every deeper overlap is reported, and touching or separated cells never
/// are.
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <cstdint>
#include <unordered_map>

#include "csqmi/core/robot_model.hpp"
#include "csqmi/mapping/occupancy_map.hpp"
#include "csqmi/mapping/voxel_key.hpp"
#include "csqmi/planning/robot.hpp"

namespace csqmi::planning {

/// Overlaps of a cell and the body shallower than this (metres) are numerical ties (see the file
/// comment).
inline constexpr double kCollisionTieTolerance_m = 1e-6;

/// Cells the robot is known to have occupied (its start, the path it drove): free by definition,
/// so that a plan can start in a fresh map where the robot's own cells were never observed.
/// Stored as one 512-bit mask per 8x8x8 block (the map's block layout).
class FreeVolume {
 public:
  /// `resolution_m` must equal the map's resolution (CollisionChecker checks it). Throws
  /// InvalidArgument unless it is positive and finite.
  explicit FreeVolume(double resolution_m);
  /// Adds every cell that overlaps the inflated body (margin included) at `pose`, and those that
  /// touch it or come within 1e-5 m of it, so that no cell the checker could report at this pose
  /// (ties included) stays an obstacle. Throws InvalidArgument for an invalid robot or a
  /// non-finite pose, OutOfRange when a cell is outside the key range.
  void addBody(const RobotModel& robot, const RobotPose& pose);
  /// Adds one cell; throws OutOfRange for a key outside the key range.
  void addCell(const mapping::VoxelKey& k);
  /// True when `k` was added. Thread-safe (const, no cache).
  [[nodiscard]] bool contains(const mapping::VoxelKey& k) const;
  /// Number of distinct cells added.
  [[nodiscard]] size_t size() const { return size_; }
  [[nodiscard]] bool empty() const { return size_ == 0; }
  [[nodiscard]] double resolution() const { return resolution_m_; }
  void clear();

  /// One block's cells as a bit mask (bit cellIndexInBlock(k)); for the checker's fast path.
  using BlockMask = std::array<uint64_t, mapping::kBlockCells / 64>;
  /// The mask of a block (key as mapping::packBlockKey), nullptr when the block holds no cell.
  [[nodiscard]] const BlockMask* findBlock(uint64_t packed_block_key) const;

 private:
  double resolution_m_;
  std::unordered_map<uint64_t, BlockMask> blocks_;
  size_t size_ = 0;
};

/// Options of the collision checker.
struct CollisionConfig {
  /// Default: occupied AND unknown cells are obstacles. false = optimistic (unknown is free, as in
  /// FCL's own octree): opt in only where unknown space may be entered.
  bool unknown_is_obstacle = true;
  /// Motion checks cover the continuous motion with checks spanning at most this fraction of a
  /// voxel of travel of any body point each (each check inflated by half its span, then refined
  /// where it touches an obstacle). In (0, 1]; 0.5 = the resolution/2 step of issue 6.
  double motion_step_fraction = 0.5;
  /// Throws InvalidArgument naming every bad field.
  void validate() const;
};

/// What the first colliding cell found was.
enum class CollisionStatus { kFree, kOccupied, kUnknown };
[[nodiscard]] const char* toString(CollisionStatus s);

/// Result of CollisionChecker::check.
struct CollisionReport {
  CollisionStatus status = CollisionStatus::kFree;
  mapping::VoxelKey cell;  ///< A colliding obstacle cell; valid unless status == kFree.
};

/// Collision checker of one robot body against one map (ValidityOracle for the planners).
///
/// Motion model of isMotionValid (robot.hpp):
///  - ground: when a and b differ in x, y: turn in place at a from a.yaw to the heading of b - a,
///    then drive straight keeping that heading (z linear from a.z to b.z; b.yaw is not reached by
///    this motion). When they coincide in x, y: turn in place from a.yaw to b.yaw (shortest arc).
///  - aerial: straight line from a to b with the yaw interpolated along the shortest arc.
/// The continuous motion is checked, not a sampled one (sampling every resolution/2 misses cells
/// grazed between samples; tests/planning/test_collision.cpp shows it). Exact swept volumes where
/// they are simple: a ground drive at constant z (a box of length L + d for a box body, two
/// cylinders and a box for a cylinder body) and a sphere's straight motion (a capsule), in pieces
/// of at most 1 m. A box turning on the spot is first tested as the disc of its farthest corner.
/// Every other motion is split into pieces over which no body point travels more than
/// motion_step_fraction * resolution, each piece checked as the body at its midpoint inflated by
/// the farthest any body point gets from there (horizontally and vertically apart, so a planar
/// motion is never inflated into the floor), and pieces that touch an obstacle are halved until a
/// pose collides (invalid) or the inflation is below the tie tolerance (free). Rotation of a
/// cylinder or a sphere about its vertical axis moves no point of the body as a set and costs
/// nothing. Both endpoints are checked first. Whenever a pose of the continuous motion collides
/// (beyond the tie tolerance) the motion is invalid; a motion is invalid only if one does (up to
/// the tie tolerance; a motion needing more than 65536 body checks is answered invalid).
///
/// Thread safety: every const member may be called from any number of threads at once (no mutable
/// state; scratch lives on the caller's stack).
class CollisionChecker : public ValidityOracle {
 public:
  /// Keeps references: map, robot data is copied, free volume (may be nullptr) must outlive the
  /// checker, and neither may change meanwhile. Throws InvalidArgument for an invalid robot or
  /// config, or a free volume whose resolution differs from the map's.
  CollisionChecker(const mapping::OccupancyMap& map, const RobotModel& robot,
                   CollisionConfig config = {}, const FreeVolume* free_volume = nullptr);

  /// The body at `pose` touches no obstacle cell. False for a non-finite pose.
  [[nodiscard]] bool isValid(const RobotPose& pose) const override;
  /// The motion from a to b (see the class comment) touches no obstacle cell. False for
  /// non-finite poses.
  [[nodiscard]] bool isMotionValid(const RobotPose& a, const RobotPose& b) const override;
  /// As isValid, naming a colliding cell and whether it is occupied or unknown (when several
  /// collide, which one is unspecified). Throws InvalidArgument for a non-finite pose.
  [[nodiscard]] CollisionReport check(const RobotPose& pose) const;
  /// World axis-aligned bounds of the inflated body at `pose`.
  [[nodiscard]] Eigen::AlignedBox3d bodyBounds(const RobotPose& pose) const;

  [[nodiscard]] const RobotModel& robot() const { return robot_; }
  [[nodiscard]] const CollisionConfig& config() const { return config_; }
  [[nodiscard]] const mapping::OccupancyMap& map() const { return map_; }
  [[nodiscard]] const FreeVolume* freeVolume() const { return free_volume_; }

 private:
  const mapping::OccupancyMap& map_;
  RobotModel robot_;
  CollisionConfig config_;
  const FreeVolume* free_volume_;
};

}  // namespace csqmi::planning
