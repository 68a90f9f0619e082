#include "obstacle_lookup.hpp"

#include <cmath>
#include <optional>
#include <vector>

#include "fcl_body.hpp"

namespace csqmi::planning::collision_detail {

using mapping::BlockKey;
using mapping::VoxelKey;

KeyRange keyRangeOf(const Eigen::AlignedBox3d& box, double inv_res) {
  KeyRange k;
  // Keeps the int64 conversion defined for wild poses.
  constexpr double kLim = 4.0 * mapping::kKeyLimit;
  for (int i = 0; i < 3; ++i) {
    // Cell j spans [j res, (j + 1) res]: the first with (j + 1) res > min + slack, the last with
    // j res < max - slack.
    const double a = std::clamp((box.min()[i] + kContactSlack_m) * inv_res, -kLim, kLim);
    const double b = std::clamp((box.max()[i] - kContactSlack_m) * inv_res, -kLim, kLim);
    k.lo[i] = mapping::fastFloor(a);
    k.hi[i] = -mapping::fastFloor(-b) - 1;  // ceil(b) - 1
  }
  return k;
}

ObstacleLookup::ObstacleLookup(const mapping::OccupancyMap& map, const FreeVolume* fv,
                               bool unknown_is_obstacle, const KeyRange& range)
    : map_(map),
      fv_(fv != nullptr && !fv->empty() ? fv : nullptr),
      unknown_is_obstacle_(unknown_is_obstacle),
      occupied_(map.logOddsParams().occupied) {
  for (int i = 0; i < 3; ++i) {
    b0_[i] = static_cast<int32_t>(range.lo[i] >> mapping::kBlockBits);
    nb_[i] = static_cast<int32_t>((range.hi[i] >> mapping::kBlockBits) - b0_[i] + 1);
  }
  const int64_t n = int64_t{nb_[0]} * nb_[1] * nb_[2];
  window_ = n <= kMaxWindowBlocks;
  if (!window_) return;
  int i = 0;
  for (int32_t bz = 0; bz < nb_[2]; ++bz)
    for (int32_t by = 0; by < nb_[1]; ++by)
      for (int32_t bx = 0; bx < nb_[0]; ++bx, ++i) {
        const BlockKey bk{b0_[0] + bx, b0_[1] + by, b0_[2] + bz};
        blocks_[i] = cellsOf(map_.findBlock(bk));
        if (fv_ != nullptr) masks_[i] = fv_->findBlock(mapping::packBlockKey(bk));
      }
}

namespace {

/// A few elements on the stack, more on the heap.
template <class T, size_t N>
class SmallVec {
 public:
  void push_back(const T& v) {
    if (n_ < N) {
      a_[n_] = v;
    } else {
      heap_.push_back(v);
    }
    ++n_;
  }
  [[nodiscard]] size_t size() const { return n_; }
  [[nodiscard]] const T& operator[](size_t i) const { return i < N ? a_[i] : heap_[i - N]; }
  [[nodiscard]] T& operator[](size_t i) { return i < N ? a_[i] : heap_[i - N]; }

 private:
  std::array<T, N> a_;
  std::vector<T> heap_;
  size_t n_ = 0;
};

// Plain aggregates (no default member initializers): SmallVec's inline array stays uninitialized.
struct Column {
  int32_t x, y;
};
struct Cell {
  int32_t x, y, z;
};
struct Run {  // obstacle columns x0..x1 of row y (prism), or cells x0..x1 of row (y, z) (sphere)
  int32_t x0, x1, y0, y1, z;
  bool used;
};
using Runs = SmallVec<Run, 64>;

/// Merges runs of one row with equal x-extent in consecutive rows into rectangles, in place;
/// calls test(run) for each resulting rectangle until it returns true.
template <class Test>
bool forEachMergedRect(Runs& runs, Test&& test) {
  for (size_t i = 0; i < runs.size(); ++i) {
    if (runs[i].used) continue;
    Run rect = runs[i];
    runs[i].used = true;
    // Runs are in row order (y ascending within z): a later run of the next row may extend it.
    for (size_t j = i + 1; j < runs.size(); ++j) {
      const Run& r = runs[j];
      if (r.z > rect.z || (r.z == rect.z && r.y0 > rect.y1 + 1)) break;
      if (r.used || r.z != rect.z) continue;
      if (r.y0 == rect.y1 + 1 && r.x0 == rect.x0 && r.x1 == rect.x1) {
        rect.y1 = r.y0;
        runs[j].used = true;
      }
    }
    if (test(rect)) return true;
  }
  return false;
}

/// Appends cell x of row (y, z) to the runs, extending the last run when it ends at x - 1.
void appendToRuns(int32_t x, int32_t y, int32_t z, Runs* runs) {
  const size_t n = runs->size();
  if (n > 0) {
    Run& last = (*runs)[n - 1];
    if (last.z == z && last.y0 == y && last.x1 + 1 == x) {
      last.x1 = x;
      return;
    }
  }
  runs->push_back({x, x, y, y, z, false});
}

// ---- Vertical prisms: one 2D question per column ----

/// The columns of a prism query's key range, all spanning z0..z1.
struct Columns {
  const ObstacleLookup& lookup;
  int32_t z0, z1;
  /// The lowest z of column (x, y) holding an obstacle (its class in *cls), z1 + 1 when none.
  int32_t firstObstacle(int32_t x, int32_t y, int* cls) const {
    for (int32_t z = z0; z <= z1; ++z) {
      *cls = lookup.classify(VoxelKey(x, y, z));
      if (*cls != kNotObstacle) return z;
    }
    return z1 + 1;
  }
};

/// First pass of a prism query: a column whose square's centre is inside the footprint collides
/// when it holds any obstacle cell (true, named in `report`); the columns neither surely inside
/// nor surely outside go to `shell`.
bool prismCoreCollides(const Query& q, const Shape& s, const KeyRange& range, const Columns& cols,
                       CollisionReport* report, SmallVec<Column, 128>* shell) {
  const double res = q.res, half = 0.5 * res;
  const double outer = half * std::sqrt(2.0) + kCollisionTieTolerance_m;
  for (auto y = static_cast<int32_t>(range.lo[1]); y <= range.hi[1]; ++y) {
    const double py = (y + 0.5) * res;
    const bool hit = forEachRowCell(
        s, py, 0.0, q.inv_res, range.lo[0], range.hi[0], outer,
        [&](int32_t x) { return footprintDistance(s, (x + 0.5) * res, py); },
        [&](int32_t x) {
          int cls;
          const int32_t z = cols.firstObstacle(x, y, &cls);
          if (z > cols.z1) return false;
          if (report != nullptr) *report = {statusOf(cls), VoxelKey(x, y, z)};
          return true;
        },
        [&](int32_t x) {
          shell->push_back({x, y});
        });
    if (hit) return true;
  }
  return false;
}

/// The shell test of a prism: FCL gets merged columns clipped to the middle half of the body's
/// z-interval, which every obstacle cell of these columns overlaps in z (the footprint test is
/// 2D).
struct PrismShell {
  const FclBody& body;
  const Columns& cols;
  double res, zb_lo, zb_hi;
  [[nodiscard]] bool intersects(int32_t x0, int32_t x1, int32_t y0, int32_t y1) const {
    return body.intersects(Eigen::Vector3d(x0 * res, y0 * res, zb_lo),
                           Eigen::Vector3d((x1 + 1) * res, (y1 + 1) * res, zb_hi));
  }
  /// Names a colliding cell of a colliding rectangle: the lowest obstacle cell of its first
  /// column that collides on its own (a merged box and its columns can only disagree at a tie;
  /// then any column will do).
  [[nodiscard]] CollisionReport name(const Run& r) const {
    std::optional<CollisionReport> any;
    for (int32_t y = r.y0; y <= r.y1; ++y)
      for (int32_t x = r.x0; x <= r.x1; ++x) {
        int cls;
        const int32_t z = cols.firstObstacle(x, y, &cls);
        if (z > cols.z1) continue;
        const CollisionReport rep{statusOf(cls), VoxelKey(x, y, z)};
        if (!any) any = rep;
        if (intersects(x, x, y, y)) return rep;
      }
    return *any;
  }
};

/// Vertical prism body: the question per column is 2D (every cell in the key range overlaps the
/// body's z-interval by more than the contact slack), so a column is decided by its square against
/// the footprint.
bool prismCollides(const Query& q, const Shape& s, const KeyRange& range,
                   const ObstacleLookup& lookup, CollisionReport* report) {
  const Columns cols{lookup, static_cast<int32_t>(range.lo[2]), static_cast<int32_t>(range.hi[2])};
  SmallVec<Column, 128> shell;  // columns neither surely inside nor surely outside
  if (prismCoreCollides(q, s, range, cols, report, &shell)) return true;
  if (shell.size() == 0) return false;
  // Shell columns holding an obstacle, merged into runs along x, then rectangles along y.
  Runs runs;
  for (size_t i = 0; i < shell.size(); ++i) {
    const Column c = shell[i];
    int cls;
    if (cols.firstObstacle(c.x, c.y, &cls) > cols.z1) continue;
    appendToRuns(c.x, c.y, 0, &runs);
  }
  if (runs.size() == 0) return false;
  const FclBody body(s);
  const PrismShell test{body, cols, q.res, s.cz - 0.5 * s.hz, s.cz + 0.5 * s.hz};
  return forEachMergedRect(runs, [&](const Run& r) {
    if (!test.intersects(r.x0, r.x1, r.y0, r.y1)) return false;
    if (report != nullptr) *report = test.name(r);
    return true;
  });
}

// ---- Round bodies: cells classified in 3D ----

/// First pass of a round query: a cell whose centre is inside the body collides when it is an
/// obstacle (true, named in `report`); the cells neither surely inside nor surely outside go to
/// `shell`.
bool roundCoreCollides(const Query& q, const Shape& s, const KeyRange& range,
                       const ObstacleLookup& lookup, CollisionReport* report,
                       SmallVec<Cell, 512>* shell) {
  const double res = q.res, half = 0.5 * res;
  const double outer = half * std::sqrt(3.0) + kCollisionTieTolerance_m;
  for (auto z = static_cast<int32_t>(range.lo[2]); z <= range.hi[2]; ++z) {
    const double pz = (z + 0.5) * res;
    for (auto y = static_cast<int32_t>(range.lo[1]); y <= range.hi[1]; ++y) {
      const double py = (y + 0.5) * res;
      const bool hit = forEachRowCell(
          s, py, pz, q.inv_res, range.lo[0], range.hi[0], outer,
          [&](int32_t x) { return roundDistance(s, (x + 0.5) * res, py, pz); },
          [&](int32_t x) {
            const int cls = lookup.classify(VoxelKey(x, y, z));
            if (cls == kNotObstacle) return false;
            if (report != nullptr) *report = {statusOf(cls), VoxelKey(x, y, z)};
            return true;
          },
          [&](int32_t x) {
            shell->push_back({x, y, z});
          });
      if (hit) return true;
    }
  }
  return false;
}

/// The shell test of a round body: merged rectangles of cells (one z each) against FCL.
struct RoundShell {
  const FclBody& body;
  const ObstacleLookup& lookup;
  double res;
  [[nodiscard]] bool intersects(int32_t x0, int32_t x1, int32_t y0, int32_t y1, int32_t z) const {
    return body.intersects(Eigen::Vector3d(x0 * res, y0 * res, z * res),
                           Eigen::Vector3d((x1 + 1) * res, (y1 + 1) * res, (z + 1) * res));
  }
  /// Names a colliding cell of a colliding rectangle: its first obstacle cell that collides on
  /// its own (any of them at a tie).
  [[nodiscard]] CollisionReport name(const Run& r) const {
    std::optional<CollisionReport> any;
    for (int32_t y = r.y0; y <= r.y1; ++y)
      for (int32_t x = r.x0; x <= r.x1; ++x) {
        const VoxelKey k(x, y, r.z);
        const int cls = lookup.classify(k);
        if (cls == kNotObstacle) continue;
        const CollisionReport rep{statusOf(cls), k};
        if (!any) any = rep;
        if (intersects(x, x, y, y, r.z)) return rep;
      }
    return *any;
  }
};

/// Round body (sphere, capsule): cells classified in 3D by their centre's distance to it.
bool roundCollides(const Query& q, const Shape& s, const KeyRange& range,
                   const ObstacleLookup& lookup, CollisionReport* report) {
  SmallVec<Cell, 512> shell;
  if (roundCoreCollides(q, s, range, lookup, report, &shell)) return true;
  Runs runs;
  for (size_t i = 0; i < shell.size(); ++i) {
    const Cell k = shell[i];
    if (lookup.classify(VoxelKey(k.x, k.y, k.z)) == kNotObstacle) continue;
    appendToRuns(k.x, k.y, k.z, &runs);
  }
  if (runs.size() == 0) return false;
  const FclBody body(s);
  const RoundShell test{body, lookup, q.res};
  return forEachMergedRect(runs, [&](const Run& r) {
    if (!test.intersects(r.x0, r.x1, r.y0, r.y1, r.z)) return false;
    if (report != nullptr) *report = test.name(r);
    return true;
  });
}

}  // namespace

bool shapeCollides(const Query& q, const Shape& s, CollisionReport* report) {
  KeyRange range = keyRangeOf(shapeBounds(s), q.inv_res);
  if (!range.insideKeyLimits()) {
    // Cells beyond the key range cannot be stored: they are unknown.
    if (q.unknown_is_obstacle) {
      if (report != nullptr) {
        KeyRange c = range;
        c.clip();
        *report = {CollisionStatus::kUnknown,
                   VoxelKey(static_cast<int32_t>(c.lo[0]), static_cast<int32_t>(c.lo[1]),
                            static_cast<int32_t>(c.lo[2]))};
      }
      return true;
    }
    if (!range.clip()) return false;
  }
  const ObstacleLookup lookup(q.map, q.fv, q.unknown_is_obstacle, range);
  return s.isPrism() ? prismCollides(q, s, range, lookup, report)
                     : roundCollides(q, s, range, lookup, report);
}

}  // namespace csqmi::planning::collision_detail
