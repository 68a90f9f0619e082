#include "csqmi/mapping/occupancy_map.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <sstream>

#include "csqmi/core/error.hpp"

namespace csqmi::mapping {

namespace {
std::string keyText(const VoxelKey& k) {
  std::ostringstream os;
  os << "(" << k.x << ", " << k.y << ", " << k.z << ")";
  return os.str();
}
}  // namespace

uint64_t OccupancyMap::nextStamp() {
  static std::atomic<uint64_t> counter{1};
  return counter.fetch_add(1, std::memory_order_relaxed);
}

OccupancyMap::OccupancyMap(const MapConfig& config)
    : config_(config),
      lo_((config.validate(), config.occupancy)),
      inv_res_(1.0 / config.resolution_m) {}

OccupancyMap::OccupancyMap(const OccupancyMap& other)
    : config_(other.config_), lo_(other.lo_), inv_res_(other.inv_res_) {
  copyFrom(other);
}

OccupancyMap& OccupancyMap::operator=(const OccupancyMap& other) {
  if (this != &other) {
    config_ = other.config_;
    lo_ = other.lo_;
    inv_res_ = other.inv_res_;
    clear();
    copyFrom(other);
  }
  return *this;
}

OccupancyMap::OccupancyMap(OccupancyMap&& other) noexcept
    : config_(other.config_), lo_(other.lo_), inv_res_(other.inv_res_) {
  moveFrom(other);
}

OccupancyMap& OccupancyMap::operator=(OccupancyMap&& other) noexcept {
  if (this != &other) {
    config_ = other.config_;
    lo_ = other.lo_;
    inv_res_ = other.inv_res_;
    moveFrom(other);
  }
  return *this;
}

void OccupancyMap::moveFrom(OccupancyMap& other) noexcept {
  table_ = std::move(other.table_);
  blocks_ = std::move(other.blocks_);
  num_known_ = other.num_known_;
  version_ = std::max(version_, other.version_) + 1;
  owner_stamp_ = other.owner_stamp_;
  change_logging_ = other.change_logging_;
  change_log_base_ = other.change_log_base_;
  change_log_ = std::move(other.change_log_);
  epoch_ = nextStamp();
  // The moved-from map is empty and valid; its accessors see a new epoch.
  other.table_.clear();
  other.blocks_.clear();
  other.num_known_ = 0;
  ++other.version_;
  other.epoch_ = nextStamp();
  other.owner_stamp_ = nextStamp();
  other.change_log_.clear();
  other.change_log_base_ = changeLogEnd() + 1;  // no earlier cursor of `other` is covered
}

void OccupancyMap::copyFrom(const OccupancyMap& other) {
  blocks_.reserve(other.blocks_.size());
  for (const auto& b : other.blocks_) {
    auto nb = std::make_shared<Block>(*b);
    nb->cow_stamp = owner_stamp_;
    nb->index = static_cast<uint32_t>(blocks_.size());
    blocks_.push_back(nb);
    table_.insert(packBlockKey(b->key), nb.get());
  }
  num_known_ = other.num_known_;
  version_ = std::max(version_, other.version_) + 1;
  epoch_ = nextStamp();
}

OccupancyMap OccupancyMap::snapshot() {
  OccupancyMap s(config_);
  s.table_ = table_;
  s.blocks_ = blocks_;
  s.num_known_ = num_known_;
  s.version_ = version_;
  // The state-change log too, so that a consumer (a frontier tracker) can work on the snapshot in
  // another thread and hand its consumed cursor back to the writer for trimChangeLog().
  s.change_logging_ = change_logging_;
  s.change_log_base_ = change_log_base_;
  s.change_log_ = change_log_;
  // Neither map may now write a shared block in place: both get fresh owner stamps, so the first
  // write of either to any block clones it (getOrCreateBlock, eraseCell).
  owner_stamp_ = nextStamp();
  s.owner_stamp_ = nextStamp();
  return s;
}

VoxelKey OccupancyMap::coordToKey(const Eigen::Vector3d& p) const {
  VoxelKey k;
  if (!coordToKeyChecked(p, &k)) {
    std::ostringstream os;
    os.precision(10);
    os << "point (" << p.x() << ", " << p.y() << ", " << p.z() << ") is "
       << (p.allFinite() ? "outside the map's key range (|coordinate| < "
                         : "not finite (key range |coordinate| < ")
       << kKeyLimit * config_.resolution_m << " m at resolution " << config_.resolution_m << " m)";
    throw OutOfRange(os.str());
  }
  return k;
}

void OccupancyMap::throwInvalidKey(const char* where, const VoxelKey& k) const {
  throw OutOfRange(std::string(where) + ": key " + keyText(k) + " is outside the key range");
}

void OccupancyMap::throwNaNDelta(const char* where) {
  throw InvalidArgument(std::string(where) + ": delta is NaN");
}

void OccupancyMap::checkRay(const char* where, const Eigen::Vector3d& origin,
                            const Eigen::Vector3d& dir, double max_range_m) const {
  if (!dir.allFinite() || !(std::abs(dir.norm() - 1.0) <= 1e-6)) {
    std::ostringstream os;
    os.precision(10);
    os << where << ": dir (" << dir.transpose() << ") must be a finite unit vector";
    throw InvalidArgument(os.str());
  }
  if (!origin.allFinite()) {
    std::ostringstream os;
    os << where << ": origin (" << origin.transpose() << ") is not finite";
    throw InvalidArgument(os.str());
  }
  if (std::isnan(max_range_m)) throw InvalidArgument(std::string(where) + ": max_range_m is NaN");
  VoxelKey k;
  if (!coordToKeyChecked(origin, &k)) {
    std::ostringstream os;
    os.precision(10);
    os << where << ": origin (" << origin.transpose() << ") is outside the map's key range";
    throw OutOfRange(os.str());
  }
}

Block& OccupancyMap::getOrCreateBlock(const BlockKey& bk) {
  const uint64_t packed = packBlockKey(bk);
  ++version_;
  if (Block** ref = table_.findRef(packed)) {
    Block* b = *ref;
    if (b->cow_stamp != owner_stamp_) {
      // Shared with a snapshot (or the snapshot's own copy of a block): clone before writing.
      auto nb = std::make_shared<Block>(*b);
      nb->cow_stamp = owner_stamp_;
      Block* raw = nb.get();
      blocks_[b->index] = std::move(nb);  // drops this map's reference only
      *ref = raw;
      b = raw;
      epoch_ = nextStamp();
    }
    b->changed_version = version_;
    return *b;
  }
  auto nb = std::make_shared<Block>();
  nb->key = bk;
  nb->cow_stamp = owner_stamp_;
  nb->index = static_cast<uint32_t>(blocks_.size());
  nb->changed_version = version_;
  Block* raw = nb.get();
  blocks_.push_back(std::move(nb));
  table_.insert(packed, raw);
  // Accessors may have cached "no block here".
  epoch_ = nextStamp();
  return *raw;
}

float OccupancyMap::updateLogOdds(const VoxelKey& k, float delta) {
  if (!isValidKey(k)) throwInvalidKey("updateLogOdds", k);
  if (!(delta == delta)) throw InvalidArgument("updateLogOdds: delta is NaN");
  return updateInBlock(getOrCreateBlock(blockOf(k)), cellIndexInBlock(k), delta);
}

void OccupancyMap::setLogOdds(const VoxelKey& k, float value) {
  if (!isValidKey(k)) throwInvalidKey("setLogOdds", k);
  if (!std::isfinite(value)) {
    throw InvalidArgument("setLogOdds: value for cell " + keyText(k) + " is not finite");
  }
  Block& b = getOrCreateBlock(blockOf(k));
  float& v = b.log_odds[cellIndexInBlock(k)];
  const CellState before = stateOfLogOdds(v);
  if (before == CellState::kUnknown) recount(b, +1);
  v = value;
  if (change_logging_ && stateOfLogOdds(value) != before) change_log_.push_back(packKey(k));
}

void OccupancyMap::eraseCell(const VoxelKey& k) {
  if (!isValidKey(k)) return;
  const Block* cb = table_.find(packBlockKey(blockOf(k)));
  if (cb == nullptr || !isKnownLogOdds(cb->log_odds[cellIndexInBlock(k)])) return;
  Block& b = getOrCreateBlock(blockOf(k));
  b.log_odds[cellIndexInBlock(k)] = std::numeric_limits<float>::quiet_NaN();
  recount(b, -1);
  if (change_logging_) change_log_.push_back(packKey(k));
}

void OccupancyMap::readBlockCells(const BlockKey& bk, float* cells) const {
  const Block* b = isValidBlockKey(bk) ? table_.find(packBlockKey(bk)) : nullptr;
  if (b != nullptr) {
    std::copy(b->log_odds.begin(), b->log_odds.end(), cells);
  } else {
    std::fill(cells, cells + kBlockCells, std::numeric_limits<float>::quiet_NaN());
  }
}

uint32_t OccupancyMap::storeBlockCells(const BlockKey& bk, const float* cells) {
  if (!isValidBlockKey(bk)) throwInvalidKey("writeBlock", keyOf(bk, 0));
  uint32_t known = 0;
  for (int c = 0; c < kBlockCells; ++c) {
    const float v = cells[c];
    if (!isKnownLogOdds(v)) continue;
    if (std::isinf(v)) {
      throw InvalidArgument("writeBlock: value for cell " + keyText(keyOf(bk, c)) +
                            " is not finite");
    }
    ++known;
  }
  const Block* existing = table_.find(packBlockKey(bk));
  // A block that stays without a known cell is not created (unknown cells are not stored).
  if (existing == nullptr && known == 0) return 0;
  Block& b = getOrCreateBlock(bk);
  if (change_logging_) {
    for (int c = 0; c < kBlockCells; ++c) {
      if (stateOfLogOdds(b.log_odds[c]) != stateOfLogOdds(cells[c])) {
        change_log_.push_back(packKey(keyOf(bk, c)));
      }
    }
  }
  std::copy(cells, cells + kBlockCells, b.log_odds.begin());
  recount(b, static_cast<int64_t>(known) - static_cast<int64_t>(b.num_known));
  return known;
}

void OccupancyMap::clear() {
  table_.clear();
  blocks_.clear();
  num_known_ = 0;
  ++version_;
  epoch_ = nextStamp();
  // Every known cell just became unknown: rather than logging them all, restart the log so that
  // every consumer's cursor is no longer covered and it rebuilds.
  change_log_base_ = changeLogEnd() + 1;
  change_log_.clear();
}

void OccupancyMap::setChangeLogging(bool on) {
  if (on == change_logging_) return;
  change_logging_ = on;
  change_log_base_ = changeLogEnd() + 1;
  change_log_.clear();
}

void OccupancyMap::trimChangeLog(uint64_t before) {
  if (before <= change_log_base_) return;
  const uint64_t end = changeLogEnd();
  if (before > end) before = end;
  change_log_.erase(change_log_.begin(),
                    change_log_.begin() + static_cast<std::ptrdiff_t>(before - change_log_base_));
  change_log_base_ = before;
}

void OccupancyMap::requireCovered(uint64_t since) const {
  if (!changeLogCovers(since)) {
    throw InvalidArgument("forEachStateChangeSince: cursor " + std::to_string(since) +
                          " is not covered by the change log (entries " +
                          std::to_string(change_log_base_) + ".." + std::to_string(changeLogEnd()) +
                          (change_logging_ ? "" : ", logging off") + "): rebuild from the map");
  }
}

size_t OccupancyMap::memoryBytes() const {
  // make_shared puts the control block (two counters and a vtable pointer) next to the Block.
  constexpr size_t kControl = 16 + sizeof(void*);
  return sizeof(*this) +
         blocks_.size() * (sizeof(Block) + kControl + sizeof(std::shared_ptr<Block>)) +
         table_.memoryBytes() + change_log_.capacity() * sizeof(uint64_t);
}

CellCounts OccupancyMap::countCells() const {
  CellCounts c;
  const float thr = lo_.occupied;
  for (const auto& bp : blocks_) {
    for (float v : bp->log_odds) {
      if (!isKnownLogOdds(v)) continue;
      if (v > thr)
        ++c.occupied;
      else
        ++c.free;
    }
  }
  return c;
}

bool OccupancyMap::knownBounds(VoxelKey* min_key, VoxelKey* max_key) const {
  bool any = false;
  VoxelKey lo, hi;
  forEachKnown([&](const VoxelKey& k, float) {
    if (!any) {
      lo = hi = k;
      any = true;
      return;
    }
    for (int i = 0; i < 3; ++i) {
      lo[i] = std::min(lo[i], k[i]);
      hi[i] = std::max(hi[i], k[i]);
    }
  });
  if (any) {
    *min_key = lo;
    *max_key = hi;
  }
  return any;
}

std::optional<double> OccupancyMap::castRay(const Eigen::Vector3d& origin,
                                            const Eigen::Vector3d& dir, double max_range_m,
                                            VoxelKey* hit_key) const {
  checkRay("castRay", origin, dir, max_range_m);
  ConstAccessor acc(*this);
  const float thr = lo_.occupied;
  std::optional<double> hit;
  forEachBeamCell(origin, dir, max_range_m, config_.resolution_m,
                  [&](const VoxelKey& k, double t0, double) {
                    const float* v = acc.findLogOdds(k);
                    if (v != nullptr && *v > thr) {
                      hit = t0;
                      if (hit_key) *hit_key = k;
                      return false;
                    }
                    return true;
                  });
  return hit;
}

}  // namespace csqmi::mapping
