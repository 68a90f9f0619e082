#pragma once
/// @file Stage 1 of a planning step: what changed in the map since the previous step, as block
/// boxes (the unit of the map's change log). The later stages use them to work incrementally: the
/// roadmap re-validates where space became less free and grows where it became free, the
/// view-pose table refreshes where anything changed.
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "csqmi/mapping/occupancy_map.hpp"

namespace csqmi::planning {

/// The regions of one step's map changes, each an axis-aligned block box (world, metres).
struct MapChanges {
  /// Blocks where a cell stopped being free (turned occupied, or unknown): the roadmap re-checks
  /// its vertices and edges there.
  std::vector<Eigen::AlignedBox3d> obstacle_regions;
  /// Blocks where a cell became free, restricted to the height band the robot's base can occupy:
  /// the roadmap grows there (free blocks elsewhere would only waste samples).
  std::vector<Eigen::AlignedBox3d> free_regions;
  /// Every changed block (free ones first, then the obstacle ones): the view-pose table refreshes
  /// the poses there.
  std::vector<Eigen::AlignedBox3d> changed_regions;
};

/// The height band (world z, metres) that a robot base's body or altitude can occupy; free blocks
/// outside it do not focus the roadmap's growth.
struct HeightBand {
  double lo_m = 0.0;
  double hi_m = 0.0;
};

/// Follows the map's change log (or, without one, the blocks' versions) from step to step.
class ChangeTracker {
 public:
  /// The changes since the previous call. At the first step (`first`, or after the map's
  /// resolution changed) every block counts as newly free and none as an obstacle region. When
  /// the change log covers the cursor given to consumed(), cell state changes classify each
  /// block (free / not free); otherwise every block written since the last version is both.
  [[nodiscard]] MapChanges collect(const mapping::OccupancyMap& map, bool first,
                                   const HeightBand& base_band);
  /// The log cursor the frontier tracker has consumed, and whether the map logs changes.
  void consumed(uint64_t log_cursor, bool map_logs_changes) {
    log_cursor_ = log_cursor;
    have_cursor_ = map_logs_changes;
  }
  [[nodiscard]] uint64_t logCursor() const { return log_cursor_; }

 private:
  uint64_t log_cursor_ = 0;
  bool have_cursor_ = false;
  uint64_t last_version_ = 0;
};

/// The world box of a block (its cells' outer corners).
[[nodiscard]] Eigen::AlignedBox3d blockBox(const mapping::BlockKey& b, double resolution_m);

}  // namespace csqmi::planning
