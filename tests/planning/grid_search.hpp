#pragma once
/// @file An independent grid search oracle for planning tests: shortest paths over a regular grid
/// of robot base positions (8-connected on one floor layer, 26-connected in 3D), with a validity
/// predicate per position (the same body as the planner's), string pulling of the result where the
/// straight motion is valid, and the travel time of the pulled path under robot.hpp's model.
///
/// Nothing here uses the planning module's search code: it is Dijkstra / A* on cells, written
/// separately so that tests can compare roadmap travel times against it.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <queue>
#include <stdexcept>
#include <utility>
#include <vector>

#include "csqmi/planning/robot.hpp"

namespace csqmi::test {

/// The grid: cell centres at bounds.min() + (i + 0.5) * resolution_m on each searched axis.
struct GridSpec {
  double resolution_m = 0.1;
  Eigen::AlignedBox3d bounds;  ///< Base positions covered (x, y; z too when three_d).
  bool three_d = false;        ///< false: one layer at ground_z_m, 8-connected; true: 26-connected.
  double ground_z_m = 0.0;
};

/// The body at base position p is valid at every heading a path may use there.
using PositionPredicate = std::function<bool(const Eigen::Vector3d&)>;
/// The straight motion between two base positions is valid (heading = direction of travel).
using MotionPredicate = std::function<bool(const Eigen::Vector3d&, const Eigen::Vector3d&)>;

/// A grid path: start, cell centres, goal; and its string-pulled version.
struct GridPath {
  bool reached = false;
  std::vector<Eigen::Vector3d> points;  ///< start, centres..., goal
  std::vector<Eigen::Vector3d> pulled;  ///< string-pulled (first = start, last = goal)
  double grid_length_m = std::numeric_limits<double>::infinity();
  /// True when every pulled segment passed the motion predicate (a pair of adjacent free cells
  /// whose straight motion clips a corner is kept as it is and clears this flag).
  bool pulled_valid = true;

  /// Pulled path as waypoints: the start pose (its yaw), the corners (heading of arrival), the
  /// goal pose (its yaw).
  [[nodiscard]] planning::Waypoints waypoints(const RobotPose& start, const RobotPose& goal) const {
    planning::Waypoints wp;
    wp.push_back(start);
    for (size_t i = 1; i + 1 < pulled.size(); ++i) {
      const Eigen::Vector3d& a = pulled[i - 1];
      const Eigen::Vector3d& b = pulled[i];
      wp.emplace_back(b.x(), b.y(), b.z(), std::atan2(b.y() - a.y(), b.x() - a.x()));
    }
    wp.push_back(goal);
    return wp;
  }
};

class GridSearch {
 public:
  GridSearch(GridSpec spec, PositionPredicate free, MotionPredicate motion_free)
      : spec_(std::move(spec)), free_(std::move(free)), motion_free_(std::move(motion_free)) {
    const Eigen::Vector3d size = spec_.bounds.sizes();
    const double r = spec_.resolution_m;
    n_[0] = std::max(1, static_cast<int>(std::floor(size.x() / r + 1e-9)));
    n_[1] = std::max(1, static_cast<int>(std::floor(size.y() / r + 1e-9)));
    n_[2] = spec_.three_d ? static_cast<int>(std::floor(size.z() / r + 1e-9)) + 1 : 1;
    cells_ = static_cast<size_t>(n_[0]) * n_[1] * n_[2];
    free_cache_.assign(cells_, -1);
    for (int dz = -1; dz <= 1; ++dz) {
      if (!spec_.three_d && dz != 0) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          moves_.push_back({dx, dy, dz});
          move_len_.push_back(spec_.resolution_m * std::sqrt(double(dx * dx + dy * dy + dz * dz)));
        }
      }
    }
  }

  [[nodiscard]] size_t numCells() const { return cells_; }

  /// Centre of a cell.
  [[nodiscard]] Eigen::Vector3d centre(size_t c) const {
    const int i = static_cast<int>(c % n_[0]);
    const int j = static_cast<int>((c / n_[0]) % n_[1]);
    const int k = static_cast<int>(c / (static_cast<size_t>(n_[0]) * n_[1]));
    const double r = spec_.resolution_m;
    Eigen::Vector3d p(spec_.bounds.min().x() + (i + 0.5) * r,
                      spec_.bounds.min().y() + (j + 0.5) * r, spec_.ground_z_m);
    if (spec_.three_d) p.z() = spec_.bounds.min().z() + k * r;  // layers include both z bounds
    return p;
  }

  /// Single-source Dijkstra from `start` over the whole grid (8/26-connected, Euclidean steps).
  void solveFrom(const Eigen::Vector3d& start) {
    start_ = start;
    dist_.assign(cells_, kInf);
    parent_.assign(cells_, -1);
    using Item = std::pair<double, int64_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
    for (const auto& [c, d] : attach(start, true)) {
      if (d < dist_[c]) {
        dist_[c] = d;
        heap.emplace(d, static_cast<int64_t>(c));
      }
    }
    while (!heap.empty()) {
      // Not a structured binding: the lambda below captures d and c, and capturing structured
      // bindings is C++20 (clang-14 rejects it in C++17; g++ accepts it as an extension).
      const double d = heap.top().first;
      const int64_t c = heap.top().second;
      heap.pop();
      if (d > dist_[c]) continue;
      expand(static_cast<size_t>(c), [&](size_t nb, double step) {
        const double nd = d + step;
        if (nd < dist_[nb]) {
          dist_[nb] = nd;
          parent_[nb] = c;
          heap.emplace(nd, static_cast<int64_t>(nb));
        }
      });
    }
  }

  /// Path from the last solveFrom() start to `goal`.
  [[nodiscard]] GridPath pathTo(const Eigen::Vector3d& goal) const {
    GridPath out;
    double best = kInf;
    int64_t best_cell = -1;
    for (const auto& [c, d] : attach(goal, false)) {
      if (dist_[c] + d < best) {
        best = dist_[c] + d;
        best_cell = static_cast<int64_t>(c);
      }
    }
    if (best_cell < 0) return out;
    finish(out, start_, goal, best_cell, parent_, best);
    return out;
  }

  /// Single-query A* with the Euclidean heuristic (admissible and consistent for these steps).
  [[nodiscard]] GridPath aStar(const Eigen::Vector3d& start, const Eigen::Vector3d& goal) const {
    std::vector<double> g(cells_, kInf);
    std::vector<int64_t> parent(cells_, -1);
    std::vector<char> closed(cells_, 0);
    std::vector<double> goal_attach(cells_, kInf);
    for (const auto& [c, d] : attach(goal, false)) goal_attach[c] = d;
    using Item = std::pair<double, int64_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
    auto h = [&](size_t c) { return (centre(c) - goal).norm(); };
    for (const auto& [c, d] : attach(start, true)) {
      if (d < g[c]) {
        g[c] = d;
        heap.emplace(d + h(c), static_cast<int64_t>(c));
      }
    }
    double best = kInf;
    int64_t best_cell = -1;
    while (!heap.empty()) {
      const double f = heap.top().first;  // plain variables: captured below (see solveFrom)
      const int64_t c = heap.top().second;
      heap.pop();
      if (closed[c]) continue;
      if (f >= best) break;  // every later path costs at least f
      closed[c] = 1;
      if (g[c] + goal_attach[c] < best) {
        best = g[c] + goal_attach[c];
        best_cell = c;
      }
      expand(static_cast<size_t>(c), [&](size_t nb, double step) {
        const double ng = g[c] + step;
        if (ng < g[nb]) {
          g[nb] = ng;
          parent[nb] = c;
          heap.emplace(ng + h(nb), static_cast<int64_t>(nb));
        }
      });
    }
    GridPath out;
    if (best_cell < 0) return out;
    finish(out, start, goal, best_cell, parent, best);
    return out;
  }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  [[nodiscard]] bool cellFree(size_t c) const {
    if (free_cache_[c] < 0) free_cache_[c] = free_(centre(c)) ? 1 : 0;
    return free_cache_[c] == 1;
  }

  /// Index triple of the cell containing p (3D: the nearest layer).
  void indexOf(const Eigen::Vector3d& p, int ijk[3]) const {
    const double r = spec_.resolution_m;
    ijk[0] = static_cast<int>(std::floor((p.x() - spec_.bounds.min().x()) / r));
    ijk[1] = static_cast<int>(std::floor((p.y() - spec_.bounds.min().y()) / r));
    ijk[2] =
        spec_.three_d ? static_cast<int>(std::lround((p.z() - spec_.bounds.min().z()) / r)) : 0;
  }
  [[nodiscard]] bool inside(int i, int j, int k) const {
    return i >= 0 && j >= 0 && k >= 0 && i < n_[0] && j < n_[1] && k < n_[2];
  }
  [[nodiscard]] size_t flat(int i, int j, int k) const {
    return static_cast<size_t>(i) +
           static_cast<size_t>(n_[0]) * (j + static_cast<size_t>(n_[1]) * k);
  }

  template <class F>
  void expand(size_t c, F&& f) const {
    const int i = static_cast<int>(c % n_[0]);
    const int j = static_cast<int>((c / n_[0]) % n_[1]);
    const int k = static_cast<int>(c / (static_cast<size_t>(n_[0]) * n_[1]));
    for (size_t m = 0; m < moves_.size(); ++m) {
      const int a = i + moves_[m][0], b = j + moves_[m][1], e = k + moves_[m][2];
      if (!inside(a, b, e)) continue;
      const size_t nb = flat(a, b, e);
      if (!cellFree(nb)) continue;
      f(nb, move_len_[m]);
    }
  }

  /// Free cells of the 3x3 (3x3x3) block around the cell containing p whose straight motion
  /// to/from p is valid, with the motion's length.
  [[nodiscard]] std::vector<std::pair<size_t, double>> attach(const Eigen::Vector3d& p,
                                                              bool from_p) const {
    std::vector<std::pair<size_t, double>> out;
    int ijk[3];
    indexOf(p, ijk);
    const int rz = spec_.three_d ? 1 : 0;
    for (int dk = -rz; dk <= rz; ++dk) {
      for (int dj = -1; dj <= 1; ++dj) {
        for (int di = -1; di <= 1; ++di) {
          const int a = ijk[0] + di, b = ijk[1] + dj, e = ijk[2] + dk;
          if (!inside(a, b, e)) continue;
          const size_t c = flat(a, b, e);
          if (!cellFree(c)) continue;
          const Eigen::Vector3d q = centre(c);
          const bool ok = from_p ? motion_free_(p, q) : motion_free_(q, p);
          if (ok) out.emplace_back(c, (q - p).norm());
        }
      }
    }
    return out;
  }

  void finish(GridPath& out, const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
              int64_t last, const std::vector<int64_t>& parent, double length) const {
    std::vector<Eigen::Vector3d> rev;
    rev.push_back(goal);
    for (int64_t c = last; c >= 0; c = parent[c]) rev.push_back(centre(static_cast<size_t>(c)));
    rev.push_back(start);
    out.points.assign(rev.rbegin(), rev.rend());
    out.reached = true;
    out.grid_length_m = length;
    // Greedy string pulling: keep a corner only where the straight motion past it is invalid.
    const auto& pts = out.points;
    out.pulled.clear();
    out.pulled.push_back(pts.front());
    size_t anchor = 0;
    for (size_t j = 2; j < pts.size(); ++j) {
      if (!motion_free_(pts[anchor], pts[j])) {
        if (!motion_free_(pts[anchor], pts[j - 1])) out.pulled_valid = false;
        out.pulled.push_back(pts[j - 1]);
        anchor = j - 1;
      }
    }
    if (pts.size() >= 2 && !motion_free_(pts[anchor], pts.back())) out.pulled_valid = false;
    out.pulled.push_back(pts.back());
  }

  GridSpec spec_;
  PositionPredicate free_;
  MotionPredicate motion_free_;
  int n_[3] = {1, 1, 1};
  size_t cells_ = 0;
  std::vector<std::array<int, 3>> moves_;
  std::vector<double> move_len_;
  mutable std::vector<int8_t> free_cache_;
  Eigen::Vector3d start_ = Eigen::Vector3d::Zero();
  std::vector<double> dist_;
  std::vector<int64_t> parent_;
};

/// Travel time of a grid path under robot.hpp's model: pathDuration of the string-pulled waypoints
/// from the start pose (its yaw) to the goal pose (its yaw).
inline double gridTravelTime(const planning::RobotModel& robot, const GridPath& path,
                             const RobotPose& start, const RobotPose& goal) {
  if (!path.reached) return std::numeric_limits<double>::infinity();
  return planning::pathDuration(robot, path.waypoints(start, goal));
}

}  // namespace csqmi::test
