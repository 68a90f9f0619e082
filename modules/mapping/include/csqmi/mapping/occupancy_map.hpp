#pragma once
/// @file The sparse voxel hash map: a hash table of fixed-size dense blocks of log-odds cells.
///
/// Unknown cells are not stored (a block holds NaN for its unknown cells, and blocks with no
/// known cell are never created). Log-odds follow Charrow et al. 2015, eq. (1)-(2), with OctoMap's
/// default inverse sensor model and clamping.
///
/// Thread-safety contract:
///  - every const member function may be called from any number of threads at once, provided no
///    thread modifies that map object meanwhile (one writer, or many readers);
///  - many readers WHILE one writer integrates: the writer thread calls snapshot(), which returns a
///    read-only view sharing the blocks (O(blocks) pointer copies, no cell copied), and hands it to
///    the readers. Blocks are copy-on-write: the writer clones a shared block before its first
///    write after a snapshot, so a snapshot never changes. Readers may read a snapshot from any
///    number of threads while the writer keeps writing the original; destroying a snapshot in any
///    thread is safe. (tests/mapping/test_map_seams.cpp runs a real writer thread against readers,
///    run by hand under ThreadSanitizer without a report.)
///  - Accessors keep their own cache and must not be shared between threads. They check the map's
///    storage epoch on every access, so clear(), assignment, a move or a copy-on-write clone never
///    leaves them with a dangling block pointer.
///
/// Change tracking (for planners): version() increases with every write; blocks remember the
/// version of their last write (forEachBlockChangedSince); with setChangeLogging(true) the map also
/// logs every cell whose CellState (unknown / free / occupied) changed, read with a sequence cursor
/// (forEachStateChangeSince).
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "csqmi/mapping/occupancy.hpp"
#include "csqmi/mapping/packed_key_table.hpp"
#include "csqmi/mapping/ray_traversal.hpp"
#include "csqmi/mapping/voxel_key.hpp"

namespace csqmi::mapping {

/// Map configuration.
struct MapConfig {
  double resolution_m = 0.1;  ///< Edge length of a cell (Charrow et al. 2015, Sect. VI: 0.1 m).
  OccupancyParams occupancy;  ///< Inverse sensor model and clamping.
  /// Throws InvalidArgument naming every bad field (resolution must be positive and finite, and
  /// so must its inverse: a denormal resolution would reject every point as out of range).
  void validate() const;
};

/// Cells per block edge (8 x 8 x 8 = 512 cells, 2 KiB of float log-odds).
inline constexpr int kBlockBits = 3;
inline constexpr int kBlockEdge = 1 << kBlockBits;
inline constexpr int kBlockCells = kBlockEdge * kBlockEdge * kBlockEdge;

/// Index of a block: key >> kBlockBits on each axis.
struct BlockKey {
  int32_t x = 0, y = 0, z = 0;
  friend constexpr bool operator==(const BlockKey& a, const BlockKey& b) {
    return a.x == b.x && a.y == b.y && a.z == b.z;
  }
};

[[nodiscard]] constexpr BlockKey blockOf(const VoxelKey& k) {
  return {k.x >> kBlockBits, k.y >> kBlockBits, k.z >> kBlockBits};
}
/// Offset of a cell in its block: x fastest, then y, then z.
[[nodiscard]] constexpr int cellIndexInBlock(const VoxelKey& k) {
  constexpr int m = kBlockEdge - 1;
  return (k.x & m) | ((k.y & m) << kBlockBits) | ((k.z & m) << (2 * kBlockBits));
}
[[nodiscard]] constexpr VoxelKey keyOf(const BlockKey& b, int cell) {
  // Multiplication, not <<: left-shifting a negative block index is undefined behaviour.
  constexpr int m = kBlockEdge - 1;
  return {b.x * kBlockEdge + (cell & m), b.y * kBlockEdge + ((cell >> kBlockBits) & m),
          b.z * kBlockEdge + ((cell >> (2 * kBlockBits)) & m)};
}
/// True when the block holds keys of the key range (each index in [-2^17, 2^17), as isValidKey).
[[nodiscard]] constexpr bool isValidBlockKey(const BlockKey& b) {
  constexpr uint32_t off = static_cast<uint32_t>(kKeyLimit >> kBlockBits), span = 2u * off;
  return ((static_cast<uint32_t>(b.x) + off) < span) & ((static_cast<uint32_t>(b.y) + off) < span) &
         ((static_cast<uint32_t>(b.z) + off) < span);
}
/// 54-bit packing of a block key (block indices are within +-2^17: isValidBlockKey; others
/// alias).
[[nodiscard]] constexpr uint64_t packBlockKey(const BlockKey& b) {
  constexpr int64_t off = kKeyLimit >> kBlockBits;
  return static_cast<uint64_t>(b.x + off) | (static_cast<uint64_t>(b.y + off) << 18) |
         (static_cast<uint64_t>(b.z + off) << 36);
}
/// The inverse of packBlockKey for a valid block key (isValidBlockKey):
/// unpackBlockKey(packBlockKey(b)) == b. Keys packed from invalid blocks alias and do not round
/// trip.
[[nodiscard]] constexpr BlockKey unpackBlockKey(uint64_t packed) {
  constexpr int64_t off = kKeyLimit >> kBlockBits;
  constexpr uint64_t mask = (uint64_t{1} << 18) - 1;
  return {static_cast<int32_t>(static_cast<int64_t>(packed & mask) - off),
          static_cast<int32_t>(static_cast<int64_t>((packed >> 18) & mask) - off),
          static_cast<int32_t>(static_cast<int64_t>((packed >> 36) & mask) - off)};
}

/// True for a known cell's log-odds, false for NaN (the map's "unknown").
[[nodiscard]] inline bool isKnownLogOdds(float v) { return v == v; }

class OccupancyMap;
class ScanIntegrator;
class BlockView;

/// The map's storage of one block: opaque outside the map. Its members are private (the map, its
/// BlockView and the scan integrator reach them), so that the block layout can change (e.g.
/// compressing uniform blocks) without touching any other module: read blocks through BlockView,
/// write them through OccupancyMap::writeBlock.
class Block {
 public:
  Block() { log_odds.fill(std::numeric_limits<float>::quiet_NaN()); }
  [[nodiscard]] static bool isKnownValue(float v) { return isKnownLogOdds(v); }

 private:
  friend class OccupancyMap;
  friend class BlockView;
  friend class ScanIntegrator;
  std::array<float, kBlockCells> log_odds;  ///< NaN marks an unknown cell.
  uint32_t num_known = 0;
  uint32_t index = 0;  ///< Position in the owning map's block list.
  BlockKey key;
  uint64_t changed_version = 0;  ///< OccupancyMap::version() of the last write to this block.
  uint64_t cow_stamp = 0;        ///< Owner stamp of the map that may write it in place.
};

/// Read-only view of one stored block (or of none: a default-constructed view, what findBlock
/// returns for a block the map does not hold). As small as a pointer: fast paths that fetch the
/// blocks of a region once and then index cells (collision checks, frontier sweeps) keep arrays
/// of views. A view is valid while the map's storageEpoch() is unchanged (writes to the block's
/// cells show through it; clear(), assignment, a move or a copy-on-write clone end it).
class BlockView {
 public:
  BlockView() = default;
  /// True when the view shows a stored block.
  [[nodiscard]] explicit operator bool() const { return b_ != nullptr; }
  /// The block's index (key >> kBlockBits on each axis). Requires a stored block.
  [[nodiscard]] const BlockKey& key() const { return b_->key; }
  /// The kBlockCells log-odds of the block, indexed by cellIndexInBlock(); NaN = unknown.
  /// Requires a stored block.
  [[nodiscard]] const float* cells() const { return b_->log_odds.data(); }
  /// Log-odds of cell `cell` (cellIndexInBlock), NaN when unknown or when no block is stored.
  [[nodiscard]] float logOdds(int cell) const {
    return b_ != nullptr ? b_->log_odds[cell] : std::numeric_limits<float>::quiet_NaN();
  }
  /// Number of known cells of the block (0 for no block; may be 0 for a stored block too).
  [[nodiscard]] uint32_t numKnown() const { return b_ != nullptr ? b_->num_known : 0; }
  /// OccupancyMap::version() of the last write to the block. Requires a stored block.
  [[nodiscard]] uint64_t changedVersion() const { return b_->changed_version; }
  friend bool operator==(const BlockView& a, const BlockView& b) { return a.b_ == b.b_; }
  friend bool operator!=(const BlockView& a, const BlockView& b) { return a.b_ != b.b_; }

 private:
  friend class OccupancyMap;
  explicit BlockView(const Block* b) : b_(b) {}
  const Block* b_ = nullptr;
};

/// Counts of known cells by state.
struct CellCounts {
  size_t free = 0;
  size_t occupied = 0;
  [[nodiscard]] size_t known() const { return free + occupied; }
};

namespace detail {
/// The map's block index: packed block key -> Block* in the shared PackedKeyTable.
class BlockTable {
 public:
  BlockTable() { clear(); }
  [[nodiscard]] Block* find(uint64_t key) const {
    Block* const* v = table_.find(key);
    return v != nullptr ? *v : nullptr;
  }
  /// The slot's pointer for `key` (to replace a block in place), nullptr when absent.
  [[nodiscard]] Block** findRef(uint64_t key) { return table_.find(key); }
  /// Inserts (key -> block); key must be absent.
  void insert(uint64_t key, Block* block) { table_.insert(key, block); }
  void clear() { table_.reset(32); }
  [[nodiscard]] size_t size() const { return table_.size(); }
  [[nodiscard]] size_t memoryBytes() const { return table_.memoryBytes(); }

 private:
  PackedKeyTable<Block*> table_;
};
}  // namespace detail

/// One cell seen by a beam: key, entry and exit distance along the ray (metres, exit capped at the
/// beam's range), and occupancy probability (0.5 for an unknown cell).
struct BeamCell {
  VoxelKey key;
  double t_enter_m;
  double t_exit_m;
  double probability;
};

class ScanIntegrator;

class OccupancyMap {
 public:
  explicit OccupancyMap(const MapConfig& config = MapConfig());
  /// Deep copy (every block copied).
  OccupancyMap(const OccupancyMap& other);
  OccupancyMap& operator=(const OccupancyMap& other);
  /// Moves leave `other` empty (with its configuration) and invalidate its accessors.
  OccupancyMap(OccupancyMap&& other) noexcept;
  OccupancyMap& operator=(OccupancyMap&& other) noexcept;

  [[nodiscard]] const MapConfig& config() const { return config_; }
  [[nodiscard]] double resolution() const { return config_.resolution_m; }
  [[nodiscard]] const LogOddsParams& logOddsParams() const { return lo_; }

  // ---- coordinates ----
  /// Key of the cell containing `p`; throws OutOfRange (naming the point) if `p` is not finite or
  /// outside the key range.
  [[nodiscard]] VoxelKey coordToKey(const Eigen::Vector3d& p) const;
  /// As coordToKey, returning false instead of throwing.
  [[nodiscard]] bool coordToKeyChecked(const Eigen::Vector3d& p, VoxelKey* key) const {
    return mapping::coordToKeyChecked(p, inv_res_, key);
  }
  [[nodiscard]] Eigen::Vector3d keyToCenter(const VoxelKey& k) const {
    return mapping::keyToCenter(k, config_.resolution_m);
  }

  // ---- queries ----
  // A key outside the key range (isValidKey false) is a cell the map cannot store: every query
  // answers "unknown" for it (it never aliases onto a stored block).
  /// Pointer to the log-odds of a known cell, nullptr when the cell is unknown.
  [[nodiscard]] const float* findLogOdds(const VoxelKey& k) const {
    if (!isValidKey(k)) return nullptr;
    const Block* b = table_.find(packBlockKey(blockOf(k)));
    if (b == nullptr) return nullptr;
    const float* v = &b->log_odds[cellIndexInBlock(k)];
    return isKnownLogOdds(*v) ? v : nullptr;
  }
  [[nodiscard]] std::optional<float> logOdds(const VoxelKey& k) const {
    const float* v = findLogOdds(k);
    return v ? std::optional<float>(*v) : std::nullopt;
  }
  /// Occupancy probability; 0.5 (the uniform prior) for an unknown cell or a key outside the
  /// key range. Through the float logistic probabilityFromLogOddsF: within 1e-6 of the double
  /// 1 / (1 + exp(-l)) (tests/mapping/test_occupancy_fast.cpp checks every float log-odds of
  /// [-10, 10]), and about as fast as findLogOdds (bench/mapping/bench_queries.cpp).
  [[nodiscard]] double probability(const VoxelKey& k) const {
    const float* v = findLogOdds(k);
    return v ? static_cast<double>(probabilityFromLogOddsF(*v)) : 0.5;
  }
  [[nodiscard]] CellState state(const VoxelKey& k) const {
    const float* v = findLogOdds(k);
    if (!v) return CellState::kUnknown;
    return *v > lo_.occupied ? CellState::kOccupied : CellState::kFree;
  }
  [[nodiscard]] CellState stateOfLogOdds(float l) const {
    if (!isKnownLogOdds(l)) return CellState::kUnknown;
    return l > lo_.occupied ? CellState::kOccupied : CellState::kFree;
  }
  [[nodiscard]] bool isKnown(const VoxelKey& k) const { return findLogOdds(k) != nullptr; }
  [[nodiscard]] bool isOccupied(const VoxelKey& k) const {
    return state(k) == CellState::kOccupied;
  }

  // ---- updates (not thread-safe; see the contract above) ----
  /// Adds `delta` to a cell's log-odds (an unknown cell starts at 0, p = 0.5) and clamps to the
  /// configured bounds. Returns the new value. Throws OutOfRange for an invalid key.
  float updateLogOdds(const VoxelKey& k, float delta);
  float integrateHit(const VoxelKey& k) { return updateLogOdds(k, lo_.hit); }
  float integrateMiss(const VoxelKey& k) { return updateLogOdds(k, lo_.miss); }
  /// Stores a log-odds value as is (no clamping; for import). Throws InvalidArgument when not
  /// finite and OutOfRange for an invalid key.
  void setLogOdds(const VoxelKey& k, float value);
  /// Forgets a cell (makes it unknown again).
  void eraseCell(const VoxelKey& k);
  /// Forgets every cell. The change log restarts (consumers see changeLogCovers() == false).
  void clear();

  // ---- snapshots and change tracking ----
  /// A read-only view of the map as it is now, sharing its blocks (copy-on-write); see the
  /// thread-safety contract. Call it from the writer's thread. The snapshot is itself an
  /// OccupancyMap: every const query works on it, and writing to it clones blocks too (it never
  /// changes the original). It carries a copy of the state-change log (O(entries): trim it).
  [[nodiscard]] OccupancyMap snapshot();
  /// Increases with every write (any cell, any writer, including scan integration and clear()).
  [[nodiscard]] uint64_t version() const { return version_; }
  /// Calls f(BlockView) for every block written after version `since` (version() at the
  /// caller's last look). O(blocks).
  template <class F>
  void forEachBlockChangedSince(uint64_t since, F&& f) const {
    for (const auto& bp : blocks_)
      if (bp->changed_version > since) f(BlockView(bp.get()));
  }
  /// Turns the state-change log on or off (off by default; turning it off empties it).
  void setChangeLogging(bool on);
  [[nodiscard]] bool changeLogging() const { return change_logging_; }
  /// Sequence number one past the newest log entry: a cursor for "everything logged so far".
  [[nodiscard]] uint64_t changeLogEnd() const { return change_log_base_ + change_log_.size(); }
  /// True when every state change after cursor `since` is still in the log (false after clear(),
  /// a trim past `since`, or when logging was off meanwhile: the consumer must rebuild).
  [[nodiscard]] bool changeLogCovers(uint64_t since) const {
    return change_logging_ && since >= change_log_base_ && since <= changeLogEnd();
  }
  /// Calls f(const VoxelKey&) for every cell whose state changed after cursor `since`, oldest
  /// first; a cell may appear several times (read its current state). Throws InvalidArgument when
  /// !changeLogCovers(since).
  template <class F>
  void forEachStateChangeSince(uint64_t since, F&& f) const {
    requireCovered(since);
    for (size_t i = static_cast<size_t>(since - change_log_base_); i < change_log_.size(); ++i)
      f(unpackKey(change_log_[i]));
  }
  /// Drops log entries before cursor `before` (all consumers have read them).
  void trimChangeLog(uint64_t before);
  /// Identifies the block storage: changes whenever a cached block pointer (or a cached "no block
  /// here") may have become wrong: clear, assignment, move, a copy-on-write clone, a new block.
  /// Accessors compare it on every access.
  [[nodiscard]] uint64_t storageEpoch() const { return epoch_; }

  // ---- size and statistics ----
  [[nodiscard]] size_t numKnown() const { return num_known_; }
  [[nodiscard]] size_t numBlocks() const { return blocks_.size(); }
  /// Bytes held by the map: blocks, the hash table and the block index (shared blocks counted).
  [[nodiscard]] size_t memoryBytes() const;
  [[nodiscard]] CellCounts countCells() const;
  /// Axis-aligned bounds of the known cells (min and max key, inclusive); false when empty.
  [[nodiscard]] bool knownBounds(VoxelKey* min_key, VoxelKey* max_key) const;

  // ---- iteration ----
  /// Calls f(const VoxelKey&, float log_odds) for every known cell (block order, unspecified).
  template <class F>
  void forEachKnown(F&& f) const {
    for (const auto& bp : blocks_) {
      const Block& b = *bp;
      for (int i = 0; i < kBlockCells; ++i) {
        const float v = b.log_odds[i];
        if (isKnownLogOdds(v)) f(keyOf(b.key, i), v);
      }
    }
  }
  /// Calls f(const VoxelKey&, float log_odds) for every occupied cell.
  template <class F>
  void forEachOccupied(F&& f) const {
    const float thr = lo_.occupied;
    forEachKnown([&](const VoxelKey& k, float v) {
      if (v > thr) f(k, v);
    });
  }
  /// Calls f(BlockView) for every stored block (some may hold no known cell: numKnown() == 0).
  /// Block order, unspecified.
  template <class F>
  void forEachBlock(F&& f) const {
    for (const auto& bp : blocks_) f(BlockView(bp.get()));
  }
  /// Calls f(const VoxelKey&, CellState, float log_odds) for EVERY cell of the inclusive key box
  /// [lo, hi], unknown ones included (log_odds NaN), block by block (within a block z, y, x
  /// ascending). Keys outside the key range are clipped away. Cost O(cells in the box).
  template <class F>
  void forEachCellInBox(const VoxelKey& lo, const VoxelKey& hi, F&& f) const {
    boxBlocks(lo, hi, [&](const Block* b, const VoxelKey& c0, const VoxelKey& c1) {
      for (int32_t z = c0.z; z <= c1.z; ++z)
        for (int32_t y = c0.y; y <= c1.y; ++y)
          for (int32_t x = c0.x; x <= c1.x; ++x) {
            const VoxelKey k(x, y, z);
            const float v =
                b ? b->log_odds[cellIndexInBlock(k)] : std::numeric_limits<float>::quiet_NaN();
            f(k, stateOfLogOdds(v), v);
          }
    });
  }
  /// Calls f(const VoxelKey&, float log_odds) for every KNOWN cell of the inclusive key box;
  /// blocks that hold nothing are skipped without visiting their cells.
  template <class F>
  void forEachKnownInBox(const VoxelKey& lo, const VoxelKey& hi, F&& f) const {
    boxBlocks(lo, hi, [&](const Block* b, const VoxelKey& c0, const VoxelKey& c1) {
      if (b == nullptr || b->num_known == 0) return;
      for (int32_t z = c0.z; z <= c1.z; ++z)
        for (int32_t y = c0.y; y <= c1.y; ++y)
          for (int32_t x = c0.x; x <= c1.x; ++x) {
            const VoxelKey k(x, y, z);
            const float v = b->log_odds[cellIndexInBlock(k)];
            if (isKnownLogOdds(v)) f(k, v);
          }
    });
  }
  /// Calls f(const VoxelKey&, CellState) for the cells of the box in state `which` (unknown
  /// included when asked for).
  template <class F>
  void forEachInBox(CellState which, const VoxelKey& lo, const VoxelKey& hi, F&& f) const {
    if (which == CellState::kUnknown) {
      forEachCellInBox(lo, hi, [&](const VoxelKey& k, CellState s, float) {
        if (s == CellState::kUnknown) f(k, s);
      });
    } else {
      forEachKnownInBox(lo, hi, [&](const VoxelKey& k, float v) {
        const CellState s = stateOfLogOdds(v);
        if (s == which) f(k, s);
      });
    }
  }

  // ---- block access (bulk readers and writers) ----
  /// The stored block `b`, or an empty view when the map holds no block there (every cell
  /// unknown). A block key outside the key range (isValidBlockKey false) holds no block: it
  /// never aliases onto a stored one.
  [[nodiscard]] BlockView findBlock(const BlockKey& b) const {
    return isValidBlockKey(b) ? BlockView(table_.find(packBlockKey(b))) : BlockView();
  }
  /// Bulk write of one block: calls write(float* cells) with the block's kBlockCells log-odds
  /// (indexed by cellIndexInBlock, NaN = unknown; an absent block reads all NaN), then stores
  /// what `write` left there. The known counts follow, the version increases, the state-change
  /// log (when on) gets every cell whose state changed, and a block left without any known cell
  /// is not created. Values are stored as written (no clamping, as setLogOdds). Throws
  /// InvalidArgument (the map unchanged) when a written value is infinite, OutOfRange for a block
  /// outside the key range. Returns the block's known cells after the write.
  template <class F>
  uint32_t writeBlock(const BlockKey& b, F&& write) {
    std::array<float, kBlockCells> cells;
    readBlockCells(b, cells.data());
    write(cells.data());
    return storeBlockCells(b, cells.data());
  }

  /// Read accessor that caches the last block it touched. One per thread.
  class ConstAccessor {
   public:
    explicit ConstAccessor(const OccupancyMap& map) : map_(&map) {}
    [[nodiscard]] const float* findLogOdds(const VoxelKey& k) {
      if (!isValidKey(k)) return nullptr;
      const BlockKey bk = blockOf(k);
      if (!(valid_ && bk == last_key_ && epoch_ == map_->epoch_)) {
        last_key_ = bk;
        last_ = map_->table_.find(packBlockKey(bk));
        epoch_ = map_->epoch_;
        valid_ = true;
      }
      if (last_ == nullptr) return nullptr;
      const float* v = &last_->log_odds[cellIndexInBlock(k)];
      return isKnownLogOdds(*v) ? v : nullptr;
    }
    /// As OccupancyMap::probability (the float logistic).
    [[nodiscard]] double probability(const VoxelKey& k) {
      const float* v = findLogOdds(k);
      return v ? static_cast<double>(probabilityFromLogOddsF(*v)) : 0.5;
    }
    [[nodiscard]] CellState state(const VoxelKey& k) {
      const float* v = findLogOdds(k);
      return v ? map_->stateOfLogOdds(*v) : CellState::kUnknown;
    }

   private:
    const OccupancyMap* map_;
    const Block* last_ = nullptr;
    BlockKey last_key_;
    uint64_t epoch_ = 0;
    bool valid_ = false;
  };

  /// Read accessor that remembers up to 2^kBits blocks (direct-mapped by block key), for readers
  /// that keep returning to the same few hundred blocks: the beams of one sensor pose cross the
  /// same blocks again and again, and each miss of ConstAccessor's one-block cache costs a
  /// hash-table probe (information module, geb079, rgbd poses: 18.5 -> 13.4 ns per cell). Checks
  /// the storage epoch on every access like ConstAccessor. One per thread.
  template <int kBits = 10>
  class CachedAccessor {
   public:
    CachedAccessor() = default;
    explicit CachedAccessor(const OccupancyMap& map) { reset(map); }
    /// Attaches to `map` and forgets every cached block. O(2^kBits).
    void reset(const OccupancyMap& map) {
      map_ = &map;
      flush();
    }
    /// As OccupancyMap::findLogOdds. Requires reset() first.
    [[nodiscard]] const float* findLogOdds(const VoxelKey& k) {
      if (!isValidKey(k)) return nullptr;  // outside the key range: unknown, never aliased
      if (epoch_ != map_->epoch_) flush();
      const BlockKey bk = blockOf(k);
      if (!(valid_ && bk == last_key_)) {
        const uint64_t packed = packBlockKey(bk);
        Entry& e = entries_[(packed * 0x9E3779B97F4A7C15ull) >> (64 - kBits)];
        if (e.key != packed) {
          e.key = packed;
          e.block = map_->table_.find(packed);
        }
        last_key_ = bk;
        last_ = e.block;
        valid_ = true;
      }
      if (last_ == nullptr) return nullptr;
      const float* v = &last_->log_odds[cellIndexInBlock(k)];
      return isKnownLogOdds(*v) ? v : nullptr;
    }

   private:
    void flush() {
      entries_.fill(Entry{});
      valid_ = false;
      epoch_ = map_->epoch_;
    }
    struct Entry {
      uint64_t key = ~uint64_t{0};
      const Block* block = nullptr;
    };
    const OccupancyMap* map_ = nullptr;
    std::array<Entry, size_t{1} << kBits> entries_{};
    BlockKey last_key_;
    const Block* last_ = nullptr;
    uint64_t epoch_ = 0;
    bool valid_ = false;
  };

  /// Write accessor that caches the last block it touched.
  class Accessor {
   public:
    explicit Accessor(OccupancyMap& map) : map_(&map) {}
    /// As OccupancyMap::updateLogOdds (throws OutOfRange for an invalid key, InvalidArgument for
    /// a NaN delta).
    float updateLogOdds(const VoxelKey& k, float delta) {
      if (!isValidKey(k)) map_->throwInvalidKey("Accessor::updateLogOdds", k);
      // A NaN would be stored as "unknown" while the known counts still counted the cell.
      if (!(delta == delta)) throwNaNDelta("Accessor::updateLogOdds");
      const BlockKey bk = blockOf(k);
      if (last_ == nullptr || !(bk == last_key_) || epoch_ != map_->epoch_) {
        last_ = &map_->getOrCreateBlock(bk);
        last_key_ = bk;
        epoch_ = map_->epoch_;
      } else {
        last_->changed_version = ++map_->version_;
      }
      return map_->updateInBlock(*last_, cellIndexInBlock(k), delta);
    }

   private:
    OccupancyMap* map_;
    Block* last_ = nullptr;
    BlockKey last_key_;
    uint64_t epoch_ = 0;
  };

  /// Read-only beam traversal for the information module: visits the cells a ray from `origin`
  /// along the unit vector `dir` crosses while the entry distance is below `max_range_m`, calling
  /// visit(const BeamCell&) in order (return false from visit to stop). Allocates nothing.
  /// Returns the number of cells visited (0 when max_range_m <= 0). Throws as castRay for a bad
  /// origin, direction or range.
  template <class F>
  int64_t castBeam(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range_m,
                   F&& visit) const {
    checkRay("castBeam", origin, dir, max_range_m);
    ConstAccessor acc(*this);
    return forEachBeamCell(origin, dir, max_range_m, config_.resolution_m,
                           [&](const VoxelKey& k, double t0, double t1) {
                             const BeamCell c{k, t0, t1, acc.probability(k)};
                             return detail::invokeContinue(visit, c);
                           });
  }

  /// Distance to the first occupied cell along a ray (entry distance), or nullopt when the ray
  /// reaches max_range first (always for max_range_m <= 0; +inf: up to the key range's border);
  /// the hit cell's key goes to `hit_key` when given. Throws InvalidArgument naming `dir` unless it
  /// is a finite unit vector (|norm - 1| <= 1e-6), `origin` when not finite, `max_range_m` when
  /// NaN, and OutOfRange when the origin is outside the key range (a zero direction used to
  /// answer "no hit", a NaN origin or range too).
  [[nodiscard]] std::optional<double> castRay(const Eigen::Vector3d& origin,
                                              const Eigen::Vector3d& dir, double max_range_m,
                                              VoxelKey* hit_key = nullptr) const;

 private:
  friend class Accessor;
  friend class ScanIntegrator;
  float updateInBlock(Block& b, int cell, float delta) {
    float& v = b.log_odds[cell];
    float nv;
    bool state_changed;
    if (isKnownLogOdds(v)) {
      nv = v + delta;
      nv = nv < lo_.min ? lo_.min : (nv > lo_.max ? lo_.max : nv);
      state_changed = (nv > lo_.occupied) != (v > lo_.occupied);
    } else {
      nv = delta < lo_.min ? lo_.min : (delta > lo_.max ? lo_.max : delta);
      ++b.num_known;
      ++num_known_;
      state_changed = true;
    }
    v = nv;
    if (state_changed && change_logging_) change_log_.push_back(packKey(keyOf(b.key, cell)));
    return nv;
  }
  /// Calls f(const Block* or nullptr, VoxelKey c0, VoxelKey c1) for every block overlapping the
  /// clipped box, with the inclusive cell range of the overlap.
  template <class F>
  void boxBlocks(VoxelKey lo, VoxelKey hi, F&& f) const {
    for (int i = 0; i < 3; ++i) {
      lo[i] = std::max(lo[i], -kKeyLimit);
      hi[i] = std::min(hi[i], kKeyLimit - 1);
      if (lo[i] > hi[i]) return;
    }
    const BlockKey b0 = blockOf(lo), b1 = blockOf(hi);
    for (int32_t bz = b0.z; bz <= b1.z; ++bz)
      for (int32_t by = b0.y; by <= b1.y; ++by)
        for (int32_t bx = b0.x; bx <= b1.x; ++bx) {
          const BlockKey bk{bx, by, bz};
          const VoxelKey first = keyOf(bk, 0);
          const VoxelKey c0(std::max(lo.x, first.x), std::max(lo.y, first.y),
                            std::max(lo.z, first.z));
          const VoxelKey c1(std::min(hi.x, first.x + kBlockEdge - 1),
                            std::min(hi.y, first.y + kBlockEdge - 1),
                            std::min(hi.z, first.z + kBlockEdge - 1));
          f(static_cast<const Block*>(table_.find(packBlockKey(bk))), c0, c1);
        }
  }
  /// The block, created (all unknown) if absent, ready for writing: cloned first if a snapshot
  /// shares it, stamped with a new version. Writes through it bypass the state-change log; keep
  /// num_known consistent with recount(). (ScanIntegrator writes through it and updateInBlock.)
  Block& getOrCreateBlock(const BlockKey& b);
  /// Must be called after writing Block::log_odds directly (known counts are cached per block).
  void recount(Block& block, int64_t known_delta) {
    block.num_known = static_cast<uint32_t>(static_cast<int64_t>(block.num_known) + known_delta);
    num_known_ = static_cast<size_t>(static_cast<int64_t>(num_known_) + known_delta);
  }
  /// writeBlock's two halves: the block's cells (all NaN when absent), and storing them.
  void readBlockCells(const BlockKey& b, float* cells) const;
  uint32_t storeBlockCells(const BlockKey& b, const float* cells);
  [[noreturn]] void throwInvalidKey(const char* where, const VoxelKey& k) const;
  [[noreturn]] static void throwNaNDelta(const char* where);
  /// castRay / castBeam argument checks (see castRay).
  void checkRay(const char* where, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                double max_range_m) const;
  void requireCovered(uint64_t since) const;
  void copyFrom(const OccupancyMap& other);
  void moveFrom(OccupancyMap& other) noexcept;
  static uint64_t nextStamp();

  MapConfig config_;
  LogOddsParams lo_;
  double inv_res_;
  detail::BlockTable table_;
  std::vector<std::shared_ptr<Block>> blocks_;
  size_t num_known_ = 0;
  uint64_t version_ = 0;
  uint64_t epoch_ = nextStamp();
  uint64_t owner_stamp_ = nextStamp();
  bool change_logging_ = false;
  uint64_t change_log_base_ = 0;
  std::vector<uint64_t> change_log_;
};

}  // namespace csqmi::mapping
