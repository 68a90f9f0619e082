#pragma once
/// @file Frontier cells and greedy frontier clusters (Charrow et al. 2015, Sect. V), kept up to
/// date incrementally from the occupancy map's state-change log.
///
/// Definitions:
///  - A frontier cell is an UNKNOWN cell whose centre lies inside the exploration box (inclusive;
///    an empty box means unbounded) and which has at least one KNOWN-FREE 6-neighbour
///    (Charrow et al. 2015, Sect. V: "voxels that are unobserved but neighbor observed voxels";
///    Yamauchi 1997). The free neighbour itself may lie outside the box. Keys outside the map's key
///    range (mapping::isValidKey false) are never frontier cells (the map cannot store them).
///  - Clusters: "sampling a frontier voxel and grouping it with other voxels within a specified
///    distance (0.4 m works well in practice). This process repeats until no frontier voxels
///    remain" (Sect. V). The seed is the unclustered frontier cell with the SMALLEST PACKED KEY
///    (mapping::packKey: z, then y, then x ascending), so clustering is deterministic; it takes
///    every unclustered frontier cell whose centre is within cluster_radius_m of the seed's centre.
///    Every frontier cell is in exactly one cluster.
///
/// Incremental maintenance (FUEL-style: only the region the map changed is re-examined):
///  - A cell whose state changed can change the frontier status of itself and of its 6 neighbours,
///    nothing else; update() re-tests exactly those cells (read from the map's change log) and
///    never sweeps the map unless it must rebuild (see update()).
///  - A cluster is kept (same id, same cells) unless (a) one of its cells stopped being a frontier
///    cell, or (b) a new frontier cell lies within cluster_radius_m of its seed (the greedy rule
///    would have claimed it). Such clusters are dissolved; their remaining cells and the new
///    frontier cells are clustered again (same greedy rule, smallest key first) into clusters with
///    NEW ids. Ids increase and are never reused within one tracker, so a table keyed by cluster
///    id (view poses) refreshes exactly FrontierUpdate::clusters_removed / clusters_added.
///  - A kept cluster's free_side may change when free space grows next to it; such clusters are
///    listed in FrontierUpdate::clusters_refreshed (same id, same cells, new free_side).
///
/// The tracker is single-threaded (the planner updates it between steps); it does not own the map.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <utility>
#include <vector>

#include "csqmi/mapping/occupancy_map.hpp"
#include "csqmi/mapping/packed_key_table.hpp"
#include "csqmi/mapping/voxel_key.hpp"

namespace csqmi::planning {

/// Configuration of frontier detection and clustering.
struct FrontierConfig {
  /// Exploration box (world, metres): only cells whose centre lies inside (inclusive) can be
  /// frontier cells. Empty (the default-constructed Eigen box, or setEmpty()) = unbounded.
  Eigen::AlignedBox3d box;
  /// Clustering distance, centre to centre (Charrow et al. 2015, Sect. V: 0.4 m). Cells exactly
  /// this far apart on the grid count as within (1e-9 relative tolerance).
  double cluster_radius_m = 0.4;
  /// Clusters with fewer cells are flagged `small` (reported, never dropped). At 0.1 m a flat
  /// frontier patch filling the 0.4 m radius holds 49 cells; specks of 1-4 cells are typically
  /// holes between diverging beams or single unobserved cells inside free space, not openings a
  /// robot should drive to. FUEL drops clusters under 100 cells, but its clusters are not bounded
  /// by a radius (it splits them only above 2 m), so its threshold does not transfer.
  size_t min_cluster_cells = 5;
  /// Throws InvalidArgument naming every bad field: cluster_radius_m positive and finite; box
  /// free of NaN, and either empty on every axis (unbounded) or min <= max on every axis (bounds
  /// may be infinite, e.g. to bound x and y only).
  void validate() const;
  /// True when the box bounds the search.
  [[nodiscard]] bool bounded() const { return !box.isEmpty(); }
};

/// One frontier cluster.
struct FrontierCluster {
  uint64_t id = 0;                       ///< Unique within a tracker; never reused.
  mapping::VoxelKey seed;                ///< The cell the cluster was grown from.
  std::vector<mapping::VoxelKey> cells;  ///< Its frontier cells, ascending packed key.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< Mean of the cell centres (world).
  /// Unit vector pointing from the cluster into the known-free space it borders: the normalised
  /// sum, over every (cell, free 6-neighbour) pair, of the axis direction from the cell to that
  /// neighbour. A view pose usually lies on this side. Zero when the directions cancel (e.g. a
  /// shell of unknown cells around a free pocket).
  Eigen::Vector3d free_side = Eigen::Vector3d::Zero();
  size_t free_faces = 0;       ///< Number of (cell, free 6-neighbour) pairs (>= cells.size()).
  Eigen::AlignedBox3d bounds;  ///< World box covering the cells' volumes (not only centres).
  bool small = false;          ///< cells.size() < FrontierConfig::min_cluster_cells.

  // Eigen's AlignedBox is not nothrow-movable, which would make std::vector copy every cluster's
  // cells when it grows; its copy cannot throw, so moves are declared noexcept.
  FrontierCluster() = default;
  FrontierCluster(const FrontierCluster&) = default;
  FrontierCluster& operator=(const FrontierCluster&) = default;
  FrontierCluster(FrontierCluster&&) noexcept = default;
  FrontierCluster& operator=(FrontierCluster&&) noexcept = default;
};
static_assert(std::is_nothrow_move_constructible_v<FrontierCluster>);

/// What one update() or rebuild() did.
struct FrontierUpdate {
  size_t changes_read = 0;  ///< Change-log entries read (0 for a rebuild).
  /// Distinct cells whose frontier status was re-tested (a rebuild: the free cells swept).
  size_t cells_examined = 0;
  size_t frontier_added = 0;
  size_t frontier_removed = 0;
  std::vector<uint64_t> clusters_removed;    ///< Ids gone (ascending).
  std::vector<uint64_t> clusters_added;      ///< New ids (ascending).
  std::vector<uint64_t> clusters_refreshed;  ///< Kept ids whose free_side/free_faces changed.
  bool rebuilt = false;      ///< The frontier set was recomputed by a sweep of the map.
  double frontier_ms = 0.0;  ///< Wall time of the frontier-set update.
  double cluster_ms = 0.0;   ///< Wall time of the cluster maintenance.
};

namespace detail {
/// Hash map from packed voxel key (mapping::packKey) to a 64-bit value: the mapping module's one
/// open-addressing table, with insert() answering only whether the key was new.
class PackedKeyMap : public mapping::detail::PackedKeyTable<uint64_t> {
 public:
  /// Inserts key -> value; returns false (value untouched) when the key is already present.
  bool insert(uint64_t key, uint64_t value) {
    return mapping::detail::PackedKeyTable<uint64_t>::insert(key, value).second;
  }
};
}  // namespace detail

/// Keeps the frontier cells and clusters of one occupancy map up to date.
///
/// Usage (the caller owns the map and its change log):
/// @code
///   map.setChangeLogging(true);              // once; the tracker never turns it on
///   FrontierTracker frontiers(config);
///   ... integrate scans ...
///   FrontierUpdate u = frontiers.update(map);  // reads only the log since the last call
///   map.trimChangeLog(frontiers.consumedCursor());  // (the minimum over all log consumers)
/// @endcode
/// Without logging every update() is a full rebuild (correct, but a sweep of the map).
class FrontierTracker {
 public:
  /// Throws InvalidArgument when `config` is invalid.
  explicit FrontierTracker(FrontierConfig config = {});

  /// Brings frontiers and clusters up to date with `map`. Incremental (reads the state-change log
  /// from consumedCursor(), re-tests only changed cells and their 6 neighbours) when this is the
  /// same map object as last time, with the same resolution and occupancy threshold, and
  /// map.changeLogCovers(consumedCursor()); otherwise it calls rebuild(). The first call
  /// rebuilds. Note: assigning another map INTO the same object by move can keep the log's
  /// cursors valid while the contents changed; call rebuild() after such an assignment (copy
  /// assignment and clear() restart the log, so they are detected).
  FrontierUpdate update(const mapping::OccupancyMap& map);
  /// As update(), but `map` may be a different object than last time, provided it is the map
  /// last read or a snapshot() of it taken later (snapshots carry the writer's change log, so
  /// their cursors agree). Lets a planner thread track successive snapshots of a writer's map.
  FrontierUpdate updateFromSnapshot(const mapping::OccupancyMap& map);
  /// Recomputes the frontier set by a sweep of the map (every known-free cell tests its unknown
  /// 6-neighbours; with a box, only free cells within one cell of it), then updates the clusters
  /// from the difference to the previous set, so clusters the change did not touch keep their
  /// ids (all clusters are dropped when the resolution changed). Leaves the cursor at
  /// map.changeLogEnd().
  FrontierUpdate rebuild(const mapping::OccupancyMap& map);
  /// Forgets every frontier cell and cluster (ids keep increasing); the next update() rebuilds.
  void reset();

  [[nodiscard]] const FrontierConfig& config() const { return config_; }
  [[nodiscard]] bool isFrontier(const mapping::VoxelKey& k) const {
    return mapping::isValidKey(k) && frontier_.find(mapping::packKey(k)) != nullptr;
  }
  [[nodiscard]] size_t numFrontierCells() const { return frontier_.size(); }
  /// Calls f(const mapping::VoxelKey&) for every frontier cell (unspecified order).
  template <class F>
  void forEachFrontierCell(F&& f) const {
    frontier_.forEach([&](uint64_t p, uint64_t) { f(mapping::unpackKey(p)); });
  }
  /// Every frontier cell, ascending packed key.
  [[nodiscard]] std::vector<mapping::VoxelKey> frontierCells() const;
  /// The clusters, ascending id (so in creation order).
  [[nodiscard]] const std::vector<FrontierCluster>& clusters() const { return clusters_; }
  /// The cluster with this id, nullptr when it does not exist (any more).
  [[nodiscard]] const FrontierCluster* cluster(uint64_t id) const;
  /// Id of the cluster holding frontier cell `k`, 0 when `k` is not a frontier cell.
  [[nodiscard]] uint64_t clusterOf(const mapping::VoxelKey& k) const;
  /// The map's change-log cursor this tracker has read up to: pass the minimum over all consumers
  /// to OccupancyMap::trimChangeLog().
  [[nodiscard]] uint64_t consumedCursor() const { return cursor_; }

 private:
  struct Removed {
    uint64_t packed;
    uint64_t cluster_id;
  };
  FrontierUpdate updateImpl(const mapping::OccupancyMap& map, bool require_same_object);
  void adoptMap(const mapping::OccupancyMap& map);
  [[nodiscard]] bool inBox(const mapping::VoxelKey& k) const {
    if (!bounded_) return true;
    return k.x >= box_lo_.x && k.x <= box_hi_.x && k.y >= box_lo_.y && k.y <= box_hi_.y &&
           k.z >= box_lo_.z && k.z <= box_hi_.z;
  }
  /// Re-clusters after the frontier set changed: `added` (value 0 in frontier_) and `removed`
  /// cells; `touched` lists cluster ids of kept frontier cells next to a change.
  void maintainClusters(const mapping::OccupancyMap& map, FrontierUpdate* out);
  // The steps of maintainClusters: the clusters to dissolve (sorted ids), their cells back to the
  // pool (with the new frontier cells), kept clusters' free sides refreshed, the pool clustered.
  [[nodiscard]] std::vector<uint64_t> dirtyClusters() const;
  [[nodiscard]] std::vector<uint64_t> dissolve(const std::vector<uint64_t>& dirty,
                                               FrontierUpdate* out);
  void refreshTouched(const mapping::OccupancyMap& map, const std::vector<uint64_t>& dirty,
                      FrontierUpdate* out);
  void clusterPool(const mapping::OccupancyMap& map, std::vector<uint64_t> pool,
                   FrontierUpdate* out);
  void bucketPool(const std::vector<uint64_t>& pool);
  void takeWithinRadius(size_t seed_index, std::vector<uint32_t>* members);
  // The steps of rebuild: the sweep of every free cell into `next`, then `next` replaces the
  // frontier set (added_, removed_ and touched_ say what changed).
  [[nodiscard]] size_t sweepFreeCells(const mapping::OccupancyMap& map,
                                      detail::PackedKeyMap* next) const;
  void replaceFrontierSet(detail::PackedKeyMap&& next);
  void finishCluster(const mapping::OccupancyMap& map, FrontierCluster* c) const;
  void computeFreeSide(const mapping::OccupancyMap& map, FrontierCluster* c) const;
  [[nodiscard]] uint64_t bucketOf(const mapping::VoxelKey& k) const;
  void addSeed(const FrontierCluster& c);
  void removeSeed(const FrontierCluster& c);
  void clearClusters();
  [[nodiscard]] FrontierCluster* findCluster(uint64_t id);
  [[nodiscard]] bool withinRadius(const mapping::VoxelKey& a, const mapping::VoxelKey& b) const {
    const int64_t dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
    return dx * dx + dy * dy + dz * dz <= radius_cells_sq_;
  }

  FrontierConfig config_;
  // The map last read and its configuration.
  const mapping::OccupancyMap* map_ = nullptr;
  bool have_state_ = false;
  double resolution_m_ = 0.0;
  float occupied_log_odds_ = 0.0f;
  uint64_t cursor_ = 0;
  // Exploration box as an inclusive key range (for the current resolution).
  bool bounded_ = false;
  mapping::VoxelKey box_lo_, box_hi_;
  // Clustering radius in cells (squared, integer); the seed / pool bucket grid has edge
  // 2^bucket_shift_ >= the radius in cells, so everything within the radius of a cell lies in the
  // 27 buckets around its bucket.
  int64_t radius_cells_sq_ = 0;
  int bucket_shift_ = 0;

  detail::PackedKeyMap frontier_;  // packed key -> cluster id (0 while being clustered)
  std::vector<FrontierCluster> clusters_;
  uint64_t next_id_ = 1;
  // Seeds on a grid of buckets (edge 2^bucket_shift_): bucket -> head of a list in seed_nodes_.
  static constexpr uint32_t kNoNode = ~uint32_t{0};
  struct SeedNode {
    mapping::VoxelKey seed;
    uint32_t next = kNoNode;
    uint64_t id = 0;
  };
  detail::PackedKeyMap seed_heads_;
  std::vector<SeedNode> seed_nodes_;
  std::vector<uint32_t> seed_free_;

  // Scratch of one update (kept to avoid reallocation).
  detail::PackedKeyMap visited_;
  std::vector<mapping::VoxelKey> log_cells_;  // distinct changed cells of this update
  std::vector<uint64_t> added_;
  std::vector<Removed> removed_;
  std::vector<uint64_t> touched_;
  std::vector<mapping::VoxelKey> pool_keys_;
  std::vector<std::pair<uint64_t, uint32_t>> pool_order_;  // (bucket, pool index), sorted
  detail::PackedKeyMap pool_buckets_;                      // bucket -> [begin, end) in pool_order_
  std::vector<uint8_t> pool_taken_;
};

/// The distinct known-free 6-neighbours of a cluster's cells in `map` (ascending packed key): the
/// free cells from which the cluster borders known space. O(6 x cells) map lookups.
[[nodiscard]] std::vector<mapping::VoxelKey> freeNeighbors(const mapping::OccupancyMap& map,
                                                           const FrontierCluster& cluster);

}  // namespace csqmi::planning
