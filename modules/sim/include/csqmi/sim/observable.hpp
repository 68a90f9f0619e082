#pragma once
/// @file The observable mask (issue 7, item 4): which ground-truth cells exploration can know.
///
/// "Observable" comes from the ground truth alone, never from what a robot happened to see: the
/// KNOWN ground-truth cells (free or occupied, never unknown) that the simulated sensor's rays
/// reach from some pose of a dense grid of collision-free poses. For each grid pose and each of
/// yaw_count headings, every pixel ray of the sensor (SensorConfig: the same image size, field
/// of view, min and max range) is walked through the truth: the free cells it passes and the
/// occupied cell it stops at are observable; a ray stopping at an unknown (solid) cell adds the
/// free cells before it only. The rules mirror what integrating a noise-free frame marks:
///  - a ray whose sensed range (sensedRange: a hair inside the hit cell) is below min_range_m
///    marks nothing (the camera returns NaN);
///  - a ray without a hit before max range marks the free cells entered below max range (the far
///    point clears space up to max range);
///  - a hit whose sensed range is not below max range counts as no hit.
/// Grid poses: the lattice points of ReachablePoses (PoseGridConfig) every grid_spacing_m in x
/// and y (0.5 m), at the lattice's base height (ground) or every level (aerial), keeping only
/// poses of the largest connected free component when reachable_only is set (a robot started in
/// the building cannot reach isolated free pockets), each heading checked for collision again.
///
/// The mask is in the WORLD's cells (World::resolution()); atResolution maps it to a map's grid.
/// Computing it costs one frame of rays per grid pose and heading; it is cached on disk keyed by
/// a hash of the world's cells, the robot (kind, body, mount, altitude bounds), the sensor's
/// geometry and this configuration.
#include <cstdint>
#include <string>
#include <vector>

#include "csqmi/mapping/voxel_key.hpp"
#include "csqmi/planning/robot.hpp"
#include "csqmi/sim/sensor.hpp"
#include "csqmi/sim/world.hpp"

namespace csqmi::sim {

/// Configuration of the observable mask.
struct ObservableConfig {
  /// The pose lattice (spacing, ground base height, aerial altitude step, threads).
  PoseGridConfig grid;
  /// Spacing of the mask's poses in x and y: an integer multiple of grid.spacing_m.
  double grid_spacing_m = 0.5;
  /// Headings per position, yaw = 2 pi k / yaw_count (8 x 58 deg covers the full circle).
  int yaw_count = 8;
  /// Only poses in the largest connected component of the lattice (ReachablePoses); false: every
  /// collision-free grid pose.
  bool reachable_only = true;
  /// Threads casting rays (0 = all hardware threads, at most 256); the mask does not depend on it.
  unsigned num_threads = 0;
  /// Throws InvalidArgument naming every bad field.
  void validate() const;
};

/// A set of cells: sorted packed keys (mapping::packKey) with their ground truth.
struct ObservableMask {
  double resolution_m = 0.0;
  std::vector<uint64_t> cells;    ///< Sorted, unique packed keys.
  std::vector<uint8_t> occupied;  ///< Parallel to cells: 1 occupied, 0 free (ground truth).
  uint64_t cache_key = 0;         ///< observableCacheKey of the inputs (0 when unknown).
  size_t num_poses = 0;           ///< Grid poses (with heading) whose rays were cast.

  [[nodiscard]] size_t size() const { return cells.size(); }
  [[nodiscard]] bool empty() const { return cells.empty(); }
  [[nodiscard]] size_t numOccupied() const;
  [[nodiscard]] size_t numFree() const { return size() - numOccupied(); }
  /// Binary search.
  [[nodiscard]] bool contains(const mapping::VoxelKey& k) const;
  /// The same cells on a grid of edge `resolution_m` (e.g. the online map's 0.1 m): the cells
  /// that contain the centre of an observable cell, occupied when any of those is. Throws
  /// InvalidArgument for a non-positive resolution.
  [[nodiscard]] ObservableMask atResolution(double resolution_m) const;
};

/// Timing and counts of one computeObservable.
struct ObservableStats {
  size_t lattice_poses = 0;  ///< Poses of the lattice considered (reachable or valid).
  size_t grid_poses = 0;     ///< Grid positions x headings with rays cast.
  uint64_t rays = 0;
  double seconds_poses = 0.0;  ///< Building ReachablePoses (collision checks).
  double seconds_rays = 0.0;
  bool from_cache = false;
};

/// The grid poses of the mask (base poses with their heading), in the order their rays are cast.
[[nodiscard]] std::vector<RobotPose> observablePoses(const World& world,
                                                     const planning::RobotModel& robot,
                                                     const ObservableConfig& config = {});
/// As above from an existing ReachablePoses (its robot and lattice must match `config.grid`).
[[nodiscard]] std::vector<RobotPose> observablePoses(const ReachablePoses& reachable,
                                                     const ObservableConfig& config);

/// Computes the mask (see the file comment). Throws InvalidArgument for invalid inputs.
[[nodiscard]] ObservableMask computeObservable(const World& world,
                                               const planning::RobotModel& robot,
                                               const SensorConfig& sensor,
                                               const ObservableConfig& config = {},
                                               ObservableStats* stats = nullptr);
/// The mask of explicit poses (no lattice, no reachability): the rays of `sensor` from each
/// robot pose's optical pose. Throws InvalidArgument for an invalid robot or sensor, a non-finite
/// pose, or num_threads > 256.
[[nodiscard]] ObservableMask observableFromPoses(const World& world,
                                                 const planning::RobotModel& robot,
                                                 const SensorConfig& sensor,
                                                 const std::vector<RobotPose>& poses,
                                                 unsigned num_threads = 1);

/// Hash of everything the mask depends on (world cells, robot geometry, sensor geometry, config,
/// the format version); threads and noise do not enter it.
[[nodiscard]] uint64_t observableCacheKey(const World& world, const planning::RobotModel& robot,
                                          const SensorConfig& sensor,
                                          const ObservableConfig& config);

/// File name of a mask in a cache directory: "observable_<16 hex digits of the key>.bin".
[[nodiscard]] std::string observableCacheFile(uint64_t cache_key);

/// Loads the mask for these inputs from `cache_dir` when a valid file for their key is there,
/// otherwise computes it and saves it there (creating the directory). A corrupt or mismatching
/// cache file is recomputed and replaced, never trusted. Throws IoError when the directory
/// cannot be created or written.
[[nodiscard]] ObservableMask loadOrComputeObservable(
    const World& world, const planning::RobotModel& robot, const SensorConfig& sensor,
    const ObservableConfig& config, const std::string& cache_dir, ObservableStats* stats = nullptr);

/// Binary mask file: magic, version, key, resolution, counts, delta-varint keys, occupancy bits
/// and a checksum. Written atomically. Throws IoError on write failure.
void saveObservable(const ObservableMask& mask, const std::string& path);
/// Throws IoError when unreadable, ParseError (naming the byte offset) when malformed.
[[nodiscard]] ObservableMask loadObservable(const std::string& path);

/// The mask's cell centres as a PCD (observable.pcd): FIELDS x y z occupied (1 / 0), binary,
/// atomically. Throws IoError on write failure.
void writeObservablePcd(const ObservableMask& mask, const std::string& path);

}  // namespace csqmi::sim
