#pragma once
// Private: a direct-mapped cache of block pointers for many rays through one const map.
#include <array>
#include <cstdint>

#include "csqmi/mapping/occupancy_map.hpp"

namespace csqmi::information::detail {

/// Like mapping::OccupancyMap::ConstAccessor (which remembers one block), but remembers up to
/// 1024 blocks: the beams of a pose cross the same blocks again and again, and each miss of the
/// one-block cache costs a hash-table probe (measured on geb079, rgbd poses: 18.5 -> 13.4 ns per
/// cell). Valid for one map that is not modified meanwhile; reset() before reuse.
class BlockCache {
 public:
  void reset(const mapping::OccupancyMap& map) {
    map_ = &map;
    entries_.fill(Entry{});
    valid_ = false;
  }
  /// Log-odds of a known cell, nullptr when unknown.
  [[nodiscard]] const float* findLogOdds(const mapping::VoxelKey& k) {
    if (!mapping::isValidKey(k)) return nullptr;  // outside the key range: unknown, never aliased
    const mapping::BlockKey bk = mapping::blockOf(k);
    if (!(valid_ && bk == last_key_)) {
      const uint64_t packed = mapping::packBlockKey(bk);
      Entry& e = entries_[(packed * 0x9E3779B97F4A7C15ull) >> (64 - kBits)];
      if (e.key != packed) {
        e.key = packed;
        e.block = map_->findBlock(bk);
      }
      last_key_ = bk;
      last_ = e.block;
      valid_ = true;
    }
    if (last_ == nullptr) return nullptr;
    const float* v = &last_->log_odds[mapping::cellIndexInBlock(k)];
    return mapping::Block::isKnownValue(*v) ? v : nullptr;
  }

 private:
  static constexpr int kBits = 10;
  struct Entry {
    uint64_t key = ~uint64_t{0};
    const mapping::Block* block = nullptr;
  };
  const mapping::OccupancyMap* map_ = nullptr;
  std::array<Entry, size_t{1} << kBits> entries_{};
  mapping::BlockKey last_key_;
  const mapping::Block* last_ = nullptr;
  bool valid_ = false;
};

}  // namespace csqmi::information::detail
