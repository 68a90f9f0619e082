#include "csqmi/mapping/occupancy_map.hpp"

#include <algorithm>
#include <sstream>

#include "csqmi/core/error.hpp"

namespace csqmi::mapping {

namespace detail {

void BlockTable::insert(uint64_t key, Block* block) {
  if (2 * (size_ + 1) > slots_.size()) rehash(slots_.size() * 2);
  size_t i = hash(key) & mask_;
  while (slots_[i].key != kEmpty) i = (i + 1) & mask_;
  slots_[i] = Slot{key, block};
  ++size_;
}

void BlockTable::rehash(size_t capacity) {
  std::vector<Slot> old;
  old.swap(slots_);
  slots_.assign(capacity, Slot{});
  mask_ = capacity - 1;
  size_ = 0;
  for (const Slot& s : old) {
    if (s.key == kEmpty) continue;
    size_t i = hash(s.key) & mask_;
    while (slots_[i].key != kEmpty) i = (i + 1) & mask_;
    slots_[i] = s;
    ++size_;
  }
}

}  // namespace detail

namespace {
std::string keyText(const VoxelKey& k) {
  std::ostringstream os;
  os << "(" << k.x << ", " << k.y << ", " << k.z << ")";
  return os.str();
}
}  // namespace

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

void OccupancyMap::copyFrom(const OccupancyMap& other) {
  blocks_.reserve(other.blocks_.size());
  for (const auto& b : other.blocks_) {
    blocks_.push_back(std::make_unique<Block>(*b));
    table_.insert(packBlockKey(b->key), blocks_.back().get());
  }
  num_known_ = other.num_known_;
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

Block& OccupancyMap::getOrCreateBlock(const BlockKey& bk) {
  const uint64_t packed = packBlockKey(bk);
  if (Block* b = table_.find(packed)) return *b;
  auto nb = std::make_unique<Block>();
  nb->key = bk;
  Block* raw = nb.get();
  blocks_.push_back(std::move(nb));
  table_.insert(packed, raw);
  return *raw;
}

float OccupancyMap::updateLogOdds(const VoxelKey& k, float delta) {
  if (!isValidKey(k))
    throw OutOfRange("updateLogOdds: key " + keyText(k) + " is outside the key range");
  if (!(delta == delta)) throw InvalidArgument("updateLogOdds: delta is NaN");
  return updateInBlock(getOrCreateBlock(blockOf(k)), cellIndexInBlock(k), delta);
}

void OccupancyMap::setLogOdds(const VoxelKey& k, float value) {
  if (!isValidKey(k))
    throw OutOfRange("setLogOdds: key " + keyText(k) + " is outside the key range");
  if (!std::isfinite(value)) {
    throw InvalidArgument("setLogOdds: value for cell " + keyText(k) + " is not finite");
  }
  Block& b = getOrCreateBlock(blockOf(k));
  float& v = b.log_odds[cellIndexInBlock(k)];
  if (!Block::isKnownValue(v)) recount(b, +1);
  v = value;
}

void OccupancyMap::eraseCell(const VoxelKey& k) {
  if (!isValidKey(k)) return;
  Block* b = table_.find(packBlockKey(blockOf(k)));
  if (b == nullptr) return;
  float& v = b->log_odds[cellIndexInBlock(k)];
  if (Block::isKnownValue(v)) {
    v = std::numeric_limits<float>::quiet_NaN();
    recount(*b, -1);
  }
}

void OccupancyMap::clear() {
  table_.clear();
  blocks_.clear();
  num_known_ = 0;
}

size_t OccupancyMap::memoryBytes() const {
  return sizeof(*this) + blocks_.size() * (sizeof(Block) + sizeof(std::unique_ptr<Block>)) +
         table_.memoryBytes();
}

CellCounts OccupancyMap::countCells() const {
  CellCounts c;
  const float thr = lo_.occupied;
  for (const auto& bp : blocks_) {
    for (float v : bp->log_odds) {
      if (!Block::isKnownValue(v)) continue;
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
