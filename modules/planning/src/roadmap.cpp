#include "csqmi/planning/roadmap.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/base/spaces/SO2StateSpace.h>
#include <ompl/datastructures/NearestNeighborsGNAT.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <queue>
#include <random>
#include <thread>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "csqmi/core/error.hpp"
#include "csqmi/core/validate.hpp"

namespace csqmi::planning {

namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
// Below this planar distance a segment is a pure turn (robot.cpp's kTinyMove: same rule, so the
// graph's costs are exactly pathDuration's).
constexpr double kTinyMove = 1e-9;
// Starts and goals of a ground robot must sit at the roadmap's base height within this.
constexpr double kGroundZTolerance_m = 1e-3;
// Rounds of search + transition checks for bodies whose yaw sweep depends on the incoming edge.
constexpr int kMaxTransitionRounds = 8;

/// What the GNAT stores: a position and the vertex id (kNone for a query point).
struct NnPoint {
  double x = 0.0, y = 0.0, z = 0.0;
  uint32_t id = kNone;
  bool operator==(const NnPoint& o) const { return id == o.id; }
  bool operator!=(const NnPoint& o) const { return id != o.id; }
};

NnPoint nnPoint(const Eigen::Vector3d& p, uint32_t id) { return {p.x(), p.y(), p.z(), id}; }

double headingOf(double ax, double ay, double bx, double by) {
  // Same expression as robot.cpp's headingOf, so headings match pathDuration bit for bit.
  return std::atan2(by - ay, bx - ax);
}
double planarDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::hypot(b.x() - a.x(), b.y() - a.y());
}
RobotPose poseAt(const Eigen::Vector3d& p, double yaw) {
  return RobotPose(p.x(), p.y(), p.z(), yaw);
}

/// b - a wrapped to (-pi, pi] for headings in [-pi, pi] (atan2's range): one correction, no fmod.
/// Equals csqmi::angleDiff up to rounding (within 1e-15), and this is the search's inner loop.
inline double headingDiff(double a, double b) {
  double d = b - a;
  if (d > kPi) {
    d -= 2.0 * kPi;
  } else if (d <= -kPi) {
    d += 2.0 * kPi;
  }
  return d;
}

/// Runs f(i) for i in [0, n) on up to `threads` threads (the caller's included). f writes only its
/// own slot, so results do not depend on the schedule. The first exception is rethrown.
template <class F>
void parallelFor(size_t n, size_t threads, F&& f) {
  threads = std::min(threads, n);
  if (threads <= 1) {
    for (size_t i = 0; i < n; ++i) f(i);
    return;
  }
  std::atomic<size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (;;) {
      const size_t i = next.fetch_add(1, std::memory_order_relaxed);
      if (i >= n) return;
      try {
        f(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next.store(n);
        return;
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(threads - 1);
  for (size_t t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

// --- OMPL adapters for simplify(): the oracle behind OMPL's validity interfaces. ---

/// Pose of an OMPL state (SE2 for ground at the fixed z; R3 x SO2 for aerial).
RobotPose poseOfState(const ob::State* s, RobotKind kind, double ground_z) {
  if (kind == RobotKind::kGround) {
    const auto* se2 = s->as<ob::SE2StateSpace::StateType>();
    return RobotPose(se2->getX(), se2->getY(), ground_z, se2->getYaw());
  }
  const auto* c = s->as<ob::CompoundState>();
  const auto* r3 = c->as<ob::RealVectorStateSpace::StateType>(0);
  const auto* so2 = c->as<ob::SO2StateSpace::StateType>(1);
  return RobotPose(r3->values[0], r3->values[1], r3->values[2], so2->value);
}

void setState(ob::State* s, RobotKind kind, const RobotPose& p) {
  if (kind == RobotKind::kGround) {
    auto* se2 = s->as<ob::SE2StateSpace::StateType>();
    se2->setXY(p.x, p.y);
    se2->setYaw(wrapAngle(p.yaw_rad));
    return;
  }
  auto* c = s->as<ob::CompoundState>();
  auto* r3 = c->as<ob::RealVectorStateSpace::StateType>(0);
  r3->values[0] = p.x;
  r3->values[1] = p.y;
  r3->values[2] = p.z;
  c->as<ob::SO2StateSpace::StateType>(1)->value = wrapAngle(p.yaw_rad);
}

class OracleValidityChecker : public ob::StateValidityChecker {
 public:
  OracleValidityChecker(const ob::SpaceInformationPtr& si, const ValidityOracle& oracle,
                        RobotKind kind, double ground_z)
      : ob::StateValidityChecker(si), oracle_(oracle), kind_(kind), ground_z_(ground_z) {}
  bool isValid(const ob::State* s) const override {
    return oracle_.isValid(poseOfState(s, kind_, ground_z_));
  }

 private:
  const ValidityOracle& oracle_;
  RobotKind kind_;
  double ground_z_;
};

/// OMPL's states carry a yaw, but along a path the heading follows the direction of travel: a
/// motion is checked at its heading of travel (the turns at the corners are checked afterwards by
/// Roadmap::pathValid, which knows the incoming headings).
class OracleMotionValidator : public ob::MotionValidator {
 public:
  OracleMotionValidator(const ob::SpaceInformationPtr& si, const ValidityOracle& oracle,
                        RobotKind kind, double ground_z)
      : ob::MotionValidator(si), oracle_(oracle), kind_(kind), ground_z_(ground_z) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    RobotPose a = poseOfState(s1, kind_, ground_z_);
    RobotPose b = poseOfState(s2, kind_, ground_z_);
    if (std::hypot(b.x - a.x, b.y - a.y) > kTinyMove) {
      const double h = headingOf(a.x, a.y, b.x, b.y);
      a.yaw_rad = h;
      b.yaw_rad = h;
    } else {
      b.yaw_rad = a.yaw_rad;
    }
    return oracle_.isMotionValid(a, b);
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    // Only used by planners that extend partially; report the start as the last valid state.
    const bool ok = checkMotion(s1, s2);
    if (!ok) {
      if (last_valid.first != nullptr) si_->copyState(last_valid.first, s1);
      last_valid.second = 0.0;
    }
    return ok;
  }

 private:
  const ValidityOracle& oracle_;
  RobotKind kind_;
  double ground_z_;
};

/// PathSimplifier whose generator is seeded (its RNG is a protected member), so simplify() is
/// reproducible instead of drawing from OMPL's global seed.
class SeededSimplifier : public og::PathSimplifier {
 public:
  SeededSimplifier(const ob::SpaceInformationPtr& si, std::uint_fast32_t seed)
      : og::PathSimplifier(si) {
    rng_.setLocalSeed(seed);
  }
};

}  // namespace

const char* toString(ReachStatus s) {
  switch (s) {
    case ReachStatus::kReached:
      return "reached";
    case ReachStatus::kGoalInvalid:
      return "goal_invalid";
    case ReachStatus::kNoConnection:
      return "no_connection";
    case ReachStatus::kStartInvalid:
      return "start_invalid";
  }
  return "?";
}

void RoadmapConfig::validate() const {
  Validator v("RoadmapConfig");
  v.check(k_neighbors >= 1, "k_neighbors", "must be at least 1");
  v.check(connection_candidates >= 1, "connection_candidates", "must be at least 1");
  v.check(goal_connection_checks >= 1, "goal_connection_checks", "must be at least 1");
  v.requirePositive(max_edge_length_m, "max_edge_length_m");
  v.requirePositive(goal_connection_radius_m, "goal_connection_radius_m");
  const bool bounds_finite = bounds.min().allFinite() && bounds.max().allFinite();
  v.check(bounds_finite && !bounds.isEmpty(), "bounds",
          "must be a finite, non-empty box (min <= max on every axis)");
  v.check(std::isnan(ground_z_m) || std::isfinite(ground_z_m), "ground_z_m",
          "must be finite or NaN (unset)");
  v.requireNonNegative(min_vertex_separation_m, "min_vertex_separation_m");
  v.requirePositive(density_radius_m, "density_radius_m");
  v.check(useful_cycle_stretch >= 1.0, "useful_cycle_stretch", "must be at least 1");
  v.requirePositive(useful_cycle_radius_m, "useful_cycle_radius_m");
  v.check(focus_fraction >= 0.0 && focus_fraction <= 1.0, "focus_fraction", "must be in [0, 1]");
  v.check(yaw_check_step_rad > 0.0 && yaw_check_step_rad <= kPi / 4.0, "yaw_check_step_rad",
          "must be in (0, pi/4]");
  v.check(num_threads >= 1, "num_threads", "must be at least 1");
  v.check(num_threads <= 256, "num_threads", "is implausibly large (> 256)");
  v.throwIfInvalid();
}

// ------------------------------------------------------------------------------------------------

struct Roadmap::Impl {
  struct Vertex {
    Eigen::Vector3d p;
    bool alive = true;
  };
  struct Edge {
    uint32_t a = 0, b = 0;
    double length_m = 0.0;
    Eigen::AlignedBox3d aabb;  // swept body, for invalidate()
    bool alive = true;
  };
  /// Directed edges (arcs) grouped by source vertex: the states of the line-graph search.
  struct Csr {
    std::vector<uint32_t> first;   // per vertex id, size V + 1
    std::vector<uint32_t> target;  // per arc
    std::vector<uint32_t> rev;     // the opposite arc
    std::vector<double> heading;   // heading of travel
    std::vector<double> drive_s;   // ground: length / v; aerial: max(length / v, |dz| / climb)
  };

  RobotModel robot;
  RoadmapConfig cfg;
  std::mt19937_64 rng;
  bool rotation_invariant = true;
  double body_r_xy = 0.0;  // horizontal bounding radius of the body (margin included)
  double body_z_lo = 0.0;  // body's z extent relative to the base
  double body_z_hi = 0.0;
  Eigen::AlignedBox3d sample_box;  // bounds with ground z / altitude bounds applied
  bool grown_once = false;

  std::vector<Vertex> vertices;
  std::vector<Edge> edges;
  struct Link {
    uint32_t edge;
    uint32_t nb;
    double length_m;
  };
  std::vector<std::vector<Link>> adj;  // incident edges per vertex
  size_t live_vertices = 0;
  size_t live_edges = 0;
  Csr csr;
  // GNAT's queries bump a mutable counter (not thread safe): const queries take this lock.
  mutable std::mutex nn_mutex;
  std::unique_ptr<ompl::NearestNeighborsGNAT<NnPoint>> nn;
  std::vector<double> local_dist_;  // scratch of usefulCycleCandidates (grow only)
  std::vector<std::pair<double, uint32_t>> local_heap_;

  Impl(const RobotModel& r, RoadmapConfig c) : robot(r), cfg(std::move(c)), rng(cfg.seed) {
    robot.validate();
    cfg.validate();
    const RobotBody& b = robot.body;
    rotation_invariant = b.shape != BodyShape::kBox;
    const double m = b.margin_m;
    body_r_xy = b.shape == BodyShape::kBox ? std::hypot(0.5 * b.length_m + m, 0.5 * b.width_m + m)
                                           : b.radius_m + m;
    if (robot.kind == RobotKind::kGround) {
      body_z_lo = b.clearance_m - m;
      body_z_hi = b.height_m + m;
    } else if (b.shape == BodyShape::kSphere) {
      body_z_lo = -(b.radius_m + m);
      body_z_hi = b.radius_m + m;
    } else {
      body_z_lo = -(0.5 * b.height_m + m);
      body_z_hi = 0.5 * b.height_m + m;
    }
    sample_box = cfg.bounds;
    if (robot.kind == RobotKind::kGround) {
      if (!std::isfinite(cfg.ground_z_m)) {
        throw InvalidArgument(
            "RoadmapConfig.ground_z_m: must be set (finite) for a ground robot: it is the base z "
            "of every vertex (the start's z)");
      }
      sample_box.min().z() = cfg.ground_z_m;
      sample_box.max().z() = cfg.ground_z_m;
    } else {
      sample_box.min().z() = std::max(cfg.bounds.min().z(), robot.min_altitude_m);
      sample_box.max().z() = std::min(cfg.bounds.max().z(), robot.max_altitude_m);
      if (sample_box.min().z() > sample_box.max().z()) {
        throw InvalidArgument(
            "RoadmapConfig.bounds: its z range does not overlap the robot's altitude bounds [" +
            std::to_string(robot.min_altitude_m) + ", " + std::to_string(robot.max_altitude_m) +
            "]");
      }
    }
    nn = std::make_unique<ompl::NearestNeighborsGNAT<NnPoint>>();
    nn->setDistanceFunction([](const NnPoint& a, const NnPoint& b) {
      const double dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
      return std::sqrt(dx * dx + dy * dy + dz * dz);
    });
    rebuildCsr();
  }

  // --- geometry and validity ---

  [[nodiscard]] Eigen::AlignedBox3d sweptBox(const Eigen::Vector3d& a,
                                             const Eigen::Vector3d& b) const {
    const Eigen::Vector3d lo(-body_r_xy, -body_r_xy, body_z_lo);
    const Eigen::Vector3d hi(body_r_xy, body_r_xy, body_z_hi);
    return Eigen::AlignedBox3d(a.cwiseMin(b) + lo, a.cwiseMax(b) + hi);
  }

  /// Yaw samples covering a half turn (the body is symmetric under a half turn), coarse first so
  /// an invalid position fails after few checks.
  [[nodiscard]] std::vector<double> halfTurnYaws() const {
    const int n = std::max(2, static_cast<int>(std::ceil(kPi / cfg.yaw_check_step_rad)));
    std::vector<double> yaws;
    std::vector<char> used(n, 0);
    for (int stride = n; stride >= 1; stride /= 2) {
      for (int i = 0; i < n; i += stride) {
        if (!used[i]) {
          used[i] = 1;
          yaws.push_back(kPi * i / n);
        }
      }
      if (stride == 1) break;
    }
    for (int i = 0; i < n; ++i) {
      if (!used[i]) yaws.push_back(kPi * i / n);
    }
    return yaws;
  }

  /// A vertex position is valid at every heading its edges may use.
  [[nodiscard]] bool vertexValid(const ValidityOracle& oracle, const Eigen::Vector3d& p) const {
    if (rotation_invariant) return oracle.isValid(poseAt(p, 0.0));
    for (double yaw : halfTurnYaws()) {
      if (!oracle.isValid(poseAt(p, yaw))) return false;
    }
    return true;
  }

  /// Turning in place at `p` from `from` to `to` is valid (the pose at `from` is assumed checked).
  [[nodiscard]] bool turnValid(const ValidityOracle& oracle, const Eigen::Vector3d& p, double from,
                               double to) const {
    if (rotation_invariant) return true;
    const double d = angleDiff(from, to);
    const int n = static_cast<int>(std::ceil(std::abs(d) / cfg.yaw_check_step_rad));
    for (int i = 1; i <= n; ++i) {
      if (!oracle.isValid(poseAt(p, from + d * i / n))) return false;
    }
    return true;
  }

  /// An edge: the straight motion at its heading of travel.
  [[nodiscard]] bool edgeValid(const ValidityOracle& oracle, const Eigen::Vector3d& a,
                               const Eigen::Vector3d& b) const {
    const double h = headingOf(a.x(), a.y(), b.x(), b.y());
    return oracle.isMotionValid(poseAt(a, h), poseAt(b, h));
  }

  // --- sampling ---

  double u01() { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

  Eigen::Vector3d drawIn(const Eigen::AlignedBox3d& box) {
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) {
      p[k] = box.min()[k] + u01() * (box.max()[k] - box.min()[k]);
    }
    if (robot.kind == RobotKind::kGround) p.z() = cfg.ground_z_m;
    return p;
  }

  // --- graph maintenance ---

  uint32_t addVertex(const Eigen::Vector3d& p) {
    const auto id = static_cast<uint32_t>(vertices.size());
    vertices.push_back({p, true});
    adj.emplace_back();
    nn->add(nnPoint(p, id));
    ++live_vertices;
    return id;
  }

  void addEdge(uint32_t a, uint32_t b) {
    const auto id = static_cast<uint32_t>(edges.size());
    const Eigen::Vector3d& pa = vertices[a].p;
    const Eigen::Vector3d& pb = vertices[b].p;
    Edge e;
    e.a = a;
    e.b = b;
    e.length_m = robot.kind == RobotKind::kGround ? planarDistance(pa, pb) : (pb - pa).norm();
    e.aabb = sweptBox(pa, pb);
    edges.push_back(e);
    adj[a].push_back({id, b, e.length_m});
    adj[b].push_back({id, a, e.length_m});
    ++live_edges;
  }

  void killEdge(uint32_t id) {
    Edge& e = edges[id];
    if (!e.alive) return;
    e.alive = false;
    for (uint32_t v : {e.a, e.b}) {
      auto& l = adj[v];
      l.erase(std::remove_if(l.begin(), l.end(), [id](const Link& k) { return k.edge == id; }),
              l.end());
    }
    --live_edges;
  }

  void killVertex(uint32_t v) {
    if (!vertices[v].alive) return;
    const std::vector<Link> incident = adj[v];
    for (const Link& k : incident) killEdge(k.edge);
    vertices[v].alive = false;
    nn->remove(nnPoint(vertices[v].p, v));
    --live_vertices;
  }

  void rebuildCsr() {
    const size_t nv = vertices.size();
    Csr c;
    c.first.assign(nv + 1, 0);
    for (const Edge& e : edges) {
      if (!e.alive) continue;
      ++c.first[e.a + 1];
      ++c.first[e.b + 1];
    }
    for (size_t v = 0; v < nv; ++v) c.first[v + 1] += c.first[v];
    const size_t na = c.first[nv];
    c.target.resize(na);
    c.rev.resize(na);
    c.heading.resize(na);
    c.drive_s.resize(na);
    std::vector<uint32_t> pos(c.first.begin(), c.first.end() - 1);
    const MotionLimits& L = robot.limits;
    auto fill = [&](uint32_t arc, uint32_t from, uint32_t to, double length) {
      const Eigen::Vector3d& a = vertices[from].p;
      const Eigen::Vector3d& b = vertices[to].p;
      c.target[arc] = to;
      c.heading[arc] = headingOf(a.x(), a.y(), b.x(), b.y());
      if (robot.kind == RobotKind::kGround) {
        c.drive_s[arc] = length / L.speed_mps;
      } else {
        c.drive_s[arc] = std::max(length / L.speed_mps, std::abs(b.z() - a.z()) / L.climb_rate_mps);
      }
    };
    for (const Edge& e : edges) {
      if (!e.alive) continue;
      const uint32_t ab = pos[e.a]++;
      const uint32_t ba = pos[e.b]++;
      fill(ab, e.a, e.b, e.length_m);
      fill(ba, e.b, e.a, e.length_m);
      c.rev[ab] = ba;
      c.rev[ba] = ab;
    }
    csr = std::move(c);
  }

  std::vector<NnPoint> nearestK(const Eigen::Vector3d& p, size_t k) const {
    std::vector<NnPoint> out;
    std::lock_guard<std::mutex> lock(nn_mutex);
    if (nn->size() > 0) nn->nearestK(nnPoint(p, kNone), k, out);
    return out;
  }

  // --- grow / invalidate ---

  /// Too close to a vertex, or max_vertices_in_radius vertices already within density_radius_m.
  [[nodiscard]] bool crowded(const Eigen::Vector3d& p) const {
    if (nn->size() == 0) return false;
    const size_t k = std::max<size_t>(1, cfg.max_vertices_in_radius);
    std::vector<NnPoint> nbh;
    nn->nearestK(nnPoint(p, kNone), k, nbh);
    auto dist = [&](const NnPoint& q) { return (Eigen::Vector3d(q.x, q.y, q.z) - p).norm(); };
    if (!nbh.empty() && dist(nbh.front()) < cfg.min_vertex_separation_m) return true;
    return cfg.max_vertices_in_radius > 0 && nbh.size() == k &&
           dist(nbh.back()) <= cfg.density_radius_m;
  }

  GrowStats grow(const ValidityOracle& oracle, size_t samples,
                 const std::vector<Eigen::AlignedBox3d>* focus) {
    GrowStats st;
    st.samples = samples;
    grown_once = true;
    // Focus boxes clipped to the sampling box, weighted by area (ground) or volume (aerial).
    std::vector<Eigen::AlignedBox3d> boxes;
    std::vector<double> cumulative;
    if (focus != nullptr) {
      double total = 0.0;
      for (const auto& f : *focus) {
        Eigen::AlignedBox3d fz = f;
        if (robot.kind == RobotKind::kGround) {
          // Ground: a focus region counts by its x, y (the body spans a slab above the floor).
          fz.min().z() = cfg.ground_z_m;
          fz.max().z() = cfg.ground_z_m;
        }
        const Eigen::AlignedBox3d b = fz.intersection(sample_box);
        if (b.isEmpty()) continue;
        const Eigen::Vector3d s = b.sizes();
        const double w = robot.kind == RobotKind::kGround ? s.x() * s.y() : s.prod();
        if (!(w > 0.0)) continue;
        total += w;
        boxes.push_back(b);
        cumulative.push_back(total);
      }
    }
    // 1. Draw every sample first (the generator's sequence does not depend on validity).
    std::vector<Eigen::Vector3d> cand(samples);
    for (size_t i = 0; i < samples; ++i) {
      if (!boxes.empty() && u01() < cfg.focus_fraction) {
        const double u = u01() * cumulative.back();
        const size_t j = std::min<size_t>(
            std::upper_bound(cumulative.begin(), cumulative.end(), u) - cumulative.begin(),
            boxes.size() - 1);
        cand[i] = drawIn(boxes[j]);
      } else {
        cand[i] = drawIn(sample_box);
      }
    }
    // 2. Crowded places: dropped without an oracle call.
    std::vector<char> keep(samples, 1);
    for (size_t i = 0; i < samples; ++i) keep[i] = crowded(cand[i]) ? 0 : 1;
    // 3. Validity, possibly on several threads.
    std::vector<char> valid(samples, 0);
    parallelFor(samples, cfg.num_threads, [&](size_t i) {
      if (keep[i]) valid[i] = vertexValid(oracle, cand[i]) ? 1 : 0;
    });
    // 4. Accept in sample order (separation also among this batch).
    std::vector<uint32_t> added;
    for (size_t i = 0; i < samples; ++i) {
      if (!keep[i]) {
        ++st.too_close;
        continue;
      }
      if (!valid[i]) {
        ++st.invalid;
        continue;
      }
      if (crowded(cand[i])) {  // again, with this batch's vertices
        ++st.too_close;
        continue;
      }
      added.push_back(addVertex(cand[i]));
    }
    st.vertices_added = added.size();
    // 5. Candidate edges: each new vertex to its k nearest (old and new) within max_edge_length_m.
    std::vector<std::pair<uint32_t, uint32_t>> pairs;
    std::vector<NnPoint> nbh;
    for (uint32_t v : added) {
      nn->nearestK(nnPoint(vertices[v].p, v), cfg.k_neighbors + 1, nbh);
      for (const NnPoint& q : nbh) {
        if (q.id == v) continue;
        const Eigen::Vector3d& pu = vertices[q.id].p;
        if ((pu - vertices[v].p).norm() > cfg.max_edge_length_m) break;  // sorted by distance
        if (planarDistance(pu, vertices[v].p) <= kTinyMove) continue;    // no heading defined
        pairs.emplace_back(std::min(v, q.id), std::max(v, q.id));
      }
    }
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    // 6. Motion checks in parallel, 7. edges added in pair order.
    std::vector<char> ok(pairs.size(), 0);
    parallelFor(pairs.size(), cfg.num_threads, [&](size_t i) {
      ok[i] = edgeValid(oracle, vertices[pairs[i].first].p, vertices[pairs[i].second].p) ? 1 : 0;
    });
    st.edges_checked = pairs.size();
    for (size_t i = 0; i < pairs.size(); ++i) {
      if (!ok[i]) continue;
      addEdge(pairs[i].first, pairs[i].second);
      ++st.edges_added;
    }

    // 8. Useful cycles (Nieuwenhuisen & Overmars 2004): k nearest neighbours rarely straddle a
    // door or a gap between obstacles, so each new vertex also tries a few vertices within
    // useful_cycle_radius_m whose graph distance exceeds useful_cycle_stretch times the straight
    // line (or that it cannot reach at all). Chunks of vertices see the edges of earlier chunks,
    // so one door is not connected again and again.
    if (cfg.useful_cycle_attempts > 0) {
      constexpr size_t kChunk = 32;
      for (size_t c0 = 0; c0 < added.size(); c0 += kChunk) {
        std::vector<std::pair<uint32_t, uint32_t>> tries;
        for (size_t i = c0; i < std::min(added.size(), c0 + kChunk); ++i) {
          if (!vertices[added[i]].alive) continue;
          usefulCycleCandidates(added[i], tries);
        }
        std::sort(tries.begin(), tries.end());
        tries.erase(std::unique(tries.begin(), tries.end()), tries.end());
        std::vector<char> tok(tries.size(), 0);
        parallelFor(tries.size(), cfg.num_threads, [&](size_t i) {
          tok[i] = edgeValid(oracle, vertices[tries[i].first].p, vertices[tries[i].second].p);
        });
        st.edges_checked += tries.size();
        for (size_t i = 0; i < tries.size(); ++i) {
          if (!tok[i] || hasEdge(tries[i].first, tries[i].second)) continue;
          addEdge(tries[i].first, tries[i].second);
          ++st.edges_added;
        }
      }
    }
    rebuildCsr();
    return st;
  }

  [[nodiscard]] bool hasEdge(uint32_t a, uint32_t b) const {
    for (const Link& k : adj[a]) {
      if (k.nb == b) return true;
    }
    return false;
  }

  /// Appends (min, max) pairs: up to useful_cycle_attempts vertices within useful_cycle_radius_m of
  /// v, not adjacent to it, whose graph distance from v exceeds useful_cycle_stretch times the
  /// straight distance; drawn at random (from the roadmap's generator) among those.
  void usefulCycleCandidates(uint32_t v, std::vector<std::pair<uint32_t, uint32_t>>& out) {
    const Eigen::Vector3d& pv = vertices[v].p;
    const double radius = std::min(cfg.useful_cycle_radius_m, cfg.max_edge_length_m);
    const double stretch = cfg.useful_cycle_stretch;
    std::vector<NnPoint> nbh;
    nn->nearestR(nnPoint(pv, v), radius, nbh);
    // Graph distances from v (edge lengths), bounded by stretch * radius.
    const double bound = stretch * radius;
    local_dist_.resize(vertices.size(), kInf);
    std::vector<uint32_t> touched{v};
    local_dist_[v] = 0.0;
    auto& heap = local_heap_;  // a min-heap on (distance, vertex), storage reused
    heap.clear();
    heap.emplace_back(0.0, v);
    const auto later = std::greater<std::pair<double, uint32_t>>();
    while (!heap.empty()) {
      std::pop_heap(heap.begin(), heap.end(), later);
      const auto [d, u] = heap.back();
      heap.pop_back();
      if (d > local_dist_[u]) continue;
      for (const Link& k : adj[u]) {
        const double nd = d + k.length_m;
        if (nd > bound || nd >= local_dist_[k.nb]) continue;
        if (local_dist_[k.nb] == kInf) touched.push_back(k.nb);
        local_dist_[k.nb] = nd;
        heap.emplace_back(nd, k.nb);
        std::push_heap(heap.begin(), heap.end(), later);
      }
    }
    std::vector<uint32_t> cand;
    for (const NnPoint& q : nbh) {
      if (q.id == v || planarDistance(vertices[q.id].p, pv) <= kTinyMove) continue;
      const double straight = robot.kind == RobotKind::kGround
                                  ? planarDistance(vertices[q.id].p, pv)
                                  : (vertices[q.id].p - pv).norm();
      if (local_dist_[q.id] > stretch * straight) cand.push_back(q.id);
    }
    for (uint32_t u : touched) local_dist_[u] = kInf;
    // Partial Fisher-Yates with the roadmap's generator: deterministic.
    const size_t n = std::min(cand.size(), cfg.useful_cycle_attempts);
    for (size_t i = 0; i < n; ++i) {
      const size_t j = i + static_cast<size_t>(rng() % (cand.size() - i));
      std::swap(cand[i], cand[j]);
      out.emplace_back(std::min(v, cand[i]), std::max(v, cand[i]));
    }
  }

  size_t invalidate(const ValidityOracle& oracle, const std::vector<Eigen::AlignedBox3d>& changed) {
    if (changed.empty()) return 0;
    auto touches = [&](const Eigen::AlignedBox3d& box) {
      for (const auto& c : changed) {
        if (box.intersects(c)) return true;
      }
      return false;
    };
    std::vector<uint32_t> vcheck;
    for (uint32_t v = 0; v < vertices.size(); ++v) {
      if (vertices[v].alive && touches(sweptBox(vertices[v].p, vertices[v].p))) vcheck.push_back(v);
    }
    std::vector<char> vok(vcheck.size(), 0);
    parallelFor(vcheck.size(), cfg.num_threads,
                [&](size_t i) { vok[i] = vertexValid(oracle, vertices[vcheck[i]].p) ? 1 : 0; });
    size_t removed = 0;
    for (size_t i = 0; i < vcheck.size(); ++i) {
      if (vok[i]) continue;
      removed += 1 + adj[vcheck[i]].size();
      killVertex(vcheck[i]);
    }
    std::vector<uint32_t> echeck;
    for (uint32_t e = 0; e < edges.size(); ++e) {
      if (edges[e].alive && touches(edges[e].aabb)) echeck.push_back(e);
    }
    std::vector<char> eok(echeck.size(), 0);
    parallelFor(echeck.size(), cfg.num_threads, [&](size_t i) {
      const Edge& e = edges[echeck[i]];
      eok[i] = edgeValid(oracle, vertices[e.a].p, vertices[e.b].p) ? 1 : 0;
    });
    for (size_t i = 0; i < echeck.size(); ++i) {
      if (eok[i]) continue;
      killEdge(echeck[i]);
      ++removed;
    }
    rebuildCsr();
    return removed;
  }

  // --- travel times ---

  /// One step of the line-graph search: from heading `h_in` at an arc's source along the arc.
  /// segmentDuration's formula (robot.cpp) with headingDiff for angleDiff, so sums equal
  /// pathDuration up to rounding (tested to 1e-9).
  [[nodiscard]] double stepCost(double h_in, uint32_t arc) const {
    const double turn_s =
        std::abs(headingDiff(h_in, csr.heading[arc])) / robot.limits.yaw_rate_radps;
    if (robot.kind == RobotKind::kGround) return turn_s + csr.drive_s[arc];
    return std::max(csr.drive_s[arc], turn_s);
  }

  struct StartArc {
    uint32_t target;
    double heading;
    double cost_s;
  };

  /// A way to finish at a goal: the last search state (an arc or a start arc) and the total time.
  struct Option {
    double cost_s;
    uint32_t state;  // kNone: the direct start -> goal motion
    uint32_t vertex;
    uint32_t rank = 0;  // the vertex's rank among the goal's nearest (0 for the direct motion)
  };

  struct Search {
    std::vector<double> dist;
    std::vector<uint32_t> parent;
  };

  [[nodiscard]] uint32_t stateTarget(uint32_t s, const std::vector<StartArc>& sa) const {
    const auto na = static_cast<uint32_t>(csr.target.size());
    return s < na ? csr.target[s] : sa[s - na].target;
  }
  [[nodiscard]] double stateHeading(uint32_t s, const std::vector<StartArc>& sa) const {
    const auto na = static_cast<uint32_t>(csr.target.size());
    return s < na ? csr.heading[s] : sa[s - na].heading;
  }

  /// Dijkstra over the directed edges; stops once every state in `needed` is settled.
  Search dijkstra(const std::vector<StartArc>& sa, std::vector<char> needed, size_t needed_count,
                  const std::unordered_set<uint64_t>& banned) const {
    const auto na = static_cast<uint32_t>(csr.target.size());
    const size_t ns = na + sa.size();
    Search s;
    s.dist.assign(ns, kInf);
    s.parent.assign(ns, kNone);
    using Item = std::pair<double, uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
    for (size_t k = 0; k < sa.size(); ++k) {
      const auto st = static_cast<uint32_t>(na + k);
      s.dist[st] = sa[k].cost_s;
      heap.emplace(sa[k].cost_s, st);
    }
    if (needed_count == 0) return s;  // no goal needs the graph
    std::vector<char> settled(ns, 0);
    // Dominance: a state reaching v more than a half turn's time after v's first settled state
    // cannot improve any successor (from the first one the robot turns to any heading in at most
    // pi / yaw_rate), so its arcs are not relaxed. Exact for both motion models; not used with
    // banned transitions (the first state may lack a transition the later one has).
    std::vector<double> first_at(vertices.size(), kInf);
    const double half_turn_s = kPi / robot.limits.yaw_rate_radps;
    const bool dominance = banned.empty();
    while (!heap.empty()) {
      const auto [d, st] = heap.top();
      heap.pop();
      if (settled[st] || d > s.dist[st]) continue;
      settled[st] = 1;
      if (needed[st]) {
        needed[st] = 0;
        if (--needed_count == 0) break;
      }
      const uint32_t v = stateTarget(st, sa);
      if (dominance) {
        if (d > first_at[v] + half_turn_s) continue;
        if (first_at[v] == kInf) first_at[v] = d;
      }
      const double h_in = stateHeading(st, sa);
      for (uint32_t j = csr.first[v]; j < csr.first[v + 1]; ++j) {
        // (U-turns along the same edge are relaxed too: never optimal, but excluding them would
        // break the dominance argument above.)
        if (!dominance && banned.count((static_cast<uint64_t>(st) << 32) | j)) continue;
        const double nd = d + stepCost(h_in, j);
        if (nd < s.dist[j]) {
          s.dist[j] = nd;
          s.parent[j] = st;
          heap.emplace(nd, j);
        }
      }
    }
    return s;
  }

  std::vector<TravelResult> travelTimes(const ValidityOracle& oracle, const RobotPose& start,
                                        const std::vector<RobotPose>& goals) const {
    if (!start.isFinite()) throw InvalidArgument("Roadmap::travelTimes: start pose is not finite");
    const bool ground = robot.kind == RobotKind::kGround;
    std::vector<TravelResult> out(goals.size());
    auto failAll = [&](ReachStatus status, const std::string& why) {
      for (auto& r : out) {
        r.status = status;
        r.reason = why;
      }
      return out;
    };
    if (ground && std::abs(start.z - cfg.ground_z_m) > kGroundZTolerance_m) {
      return failAll(ReachStatus::kStartInvalid, "start z " + std::to_string(start.z) +
                                                     " differs from the roadmap's ground z " +
                                                     std::to_string(cfg.ground_z_m));
    }
    if (!oracle.isValid(start)) return failAll(ReachStatus::kStartInvalid, "start pose collides");

    const auto na = static_cast<uint32_t>(csr.target.size());
    const double radius = cfg.goal_connection_radius_m;
    const Eigen::Vector3d ps = start.position();

    // Start arcs: the start's connection_candidates nearest vertices within the radius, all
    // checked (the turn from the start heading is part of the motion).
    std::vector<StartArc> sa;
    {
      std::vector<NnPoint> nbh = nearestK(ps, cfg.connection_candidates);
      std::vector<uint32_t> cand;
      for (const NnPoint& q : nbh) {
        const Eigen::Vector3d& pv = vertices[q.id].p;
        if ((pv - ps).norm() > radius) break;
        if (planarDistance(ps, pv) <= kTinyMove) continue;
        cand.push_back(q.id);
      }
      std::vector<char> ok(cand.size(), 0);
      parallelFor(cand.size(), cfg.num_threads, [&](size_t i) {
        const Eigen::Vector3d& pv = vertices[cand[i]].p;
        const double h = headingOf(ps.x(), ps.y(), pv.x(), pv.y());
        ok[i] = oracle.isMotionValid(start, poseAt(pv, h)) ? 1 : 0;
      });
      for (size_t i = 0; i < cand.size(); ++i) {
        if (!ok[i]) continue;
        const Eigen::Vector3d& pv = vertices[cand[i]].p;
        const double h = headingOf(ps.x(), ps.y(), pv.x(), pv.y());
        sa.push_back({cand[i], h, segmentDuration(robot, start, poseAt(pv, h), false)});
      }
    }
    // In-states of a vertex: the reverse of its out-arcs, and the start arcs ending there.
    std::unordered_map<uint32_t, std::vector<uint32_t>> start_in;
    for (size_t i = 0; i < sa.size(); ++i) {
      start_in[sa[i].target].push_back(static_cast<uint32_t>(na + i));
    }
    auto inStates = [&](uint32_t v, std::vector<uint32_t>& in) {
      in.clear();
      for (uint32_t j = csr.first[v]; j < csr.first[v + 1]; ++j) in.push_back(csr.rev[j]);
      auto it = start_in.find(v);
      if (it != start_in.end()) in.insert(in.end(), it->second.begin(), it->second.end());
    };

    // Goals: validity, candidate vertices (their connection_candidates nearest within the radius).
    std::vector<std::vector<uint32_t>> gcand(goals.size());
    std::vector<char> goal_ok(goals.size(), 0);
    for (size_t g = 0; g < goals.size(); ++g) {
      const RobotPose& goal = goals[g];
      TravelResult& r = out[g];
      if (!goal.isFinite()) {
        r.status = ReachStatus::kGoalInvalid;
        r.reason = "goal pose is not finite";
        continue;
      }
      if (ground && std::abs(goal.z - cfg.ground_z_m) > kGroundZTolerance_m) {
        r.status = ReachStatus::kGoalInvalid;
        r.reason = "goal z " + std::to_string(goal.z) + " differs from the roadmap's ground z " +
                   std::to_string(cfg.ground_z_m);
        continue;
      }
      goal_ok[g] = 1;
      for (const NnPoint& q : nearestK(goal.position(), cfg.connection_candidates)) {
        const Eigen::Vector3d& pv = vertices[q.id].p;
        if ((pv - goal.position()).norm() > radius) break;
        if (planarDistance(pv, goal.position()) <= kTinyMove) continue;
        gcand[g].push_back(q.id);
      }
    }
    std::vector<char> goal_valid(goals.size(), 0);
    parallelFor(goals.size(), cfg.num_threads, [&](size_t g) {
      if (goal_ok[g]) goal_valid[g] = oracle.isValid(goals[g]) ? 1 : 0;
    });
    for (size_t g = 0; g < goals.size(); ++g) {
      if (goal_ok[g] && !goal_valid[g]) {
        goal_ok[g] = 0;
        out[g].status = ReachStatus::kGoalInvalid;
        out[g].reason = "goal pose collides";
      }
    }
    // The search may stop once the in-states of every candidate vertex are final.
    std::vector<char> needed(na + sa.size(), 0);
    size_t needed_count = 0;
    std::vector<uint32_t> in;
    for (size_t g = 0; g < goals.size(); ++g) {
      if (!goal_ok[g]) continue;
      for (uint32_t v : gcand[g]) {
        inStates(v, in);
        for (uint32_t s : in) {
          if (!needed[s]) {
            needed[s] = 1;
            ++needed_count;
          }
        }
      }
    }

    // Motion checks of goal connections made in this query, per goal, keyed by (state, vertex);
    // transition checks (aerial box) keyed by (state, next state).
    std::vector<std::unordered_map<uint64_t, char>> goal_motion_cache(goals.size());
    std::unordered_map<uint64_t, char> transition_cache;
    std::unordered_set<uint64_t> banned;
    const bool check_transitions = !rotation_invariant && !ground;
    std::vector<Option> chosen(goals.size(), Option{kInf, kNone, kNone});
    std::vector<char> has_choice(goals.size(), 0);
    std::vector<std::string> why(goals.size());
    Search search;

    for (int round = 0;; ++round) {
      search = dijkstra(sa, needed, needed_count, banned);
      // Options per goal, ranked by total time; motions checked lazily in that order.
      std::vector<std::vector<Option>> options(goals.size());
      for (size_t g = 0; g < goals.size(); ++g) {
        if (!goal_ok[g]) continue;
        const RobotPose& goal = goals[g];
        auto& opts = options[g];
        size_t reached_candidates = 0;
        const MotionLimits& L = robot.limits;
        for (size_t rank = 0; rank < gcand[g].size(); ++rank) {
          const uint32_t v = gcand[g][rank];
          inStates(v, in);
          Option best{kInf, kNone, v, static_cast<uint32_t>(rank)};
          bool any = false;
          // segmentDuration(v at the incoming heading, goal, true), with the parts that do not
          // depend on the incoming heading computed once per vertex.
          const Eigen::Vector3d& pv = vertices[v].p;
          const double h_vg = headingOf(pv.x(), pv.y(), goal.x, goal.y);
          const double final_s = std::abs(angleDiff(h_vg, goal.yaw_rad)) / L.yaw_rate_radps;
          const double drive_s = ground ? planarDistance(pv, goal.position()) / L.speed_mps
                                        : std::max((goal.position() - pv).norm() / L.speed_mps,
                                                   std::abs(goal.z - pv.z()) / L.climb_rate_mps);
          for (uint32_t s : in) {
            if (!(search.dist[s] < kInf)) continue;
            any = true;
            const double turn_s =
                std::abs(headingDiff(stateHeading(s, sa), h_vg)) / L.yaw_rate_radps;
            const double seg_s = ground ? turn_s + drive_s : std::max(drive_s, turn_s);
            const double c = search.dist[s] + (seg_s + final_s);
            if (check_transitions) {
              opts.push_back({c, s, v, best.rank});
            } else if (c < best.cost_s) {
              best.cost_s = c;
              best.state = s;
            }
          }
          if (any) ++reached_candidates;
          if (!check_transitions && best.cost_s < kInf) opts.push_back(best);
        }
        if ((goal.position() - ps).norm() <= radius) {
          opts.push_back({segmentDuration(robot, start, goal, true), kNone, kNone});
        }
        std::sort(opts.begin(), opts.end(), [](const Option& a, const Option& b) {
          if (a.cost_s != b.cost_s) return a.cost_s < b.cost_s;
          if (a.vertex != b.vertex) return a.vertex < b.vertex;
          return a.state < b.state;
        });
        if (gcand[g].empty()) {
          why[g] = "no roadmap vertex within " + std::to_string(radius) + " m of the goal";
        } else if (sa.empty()) {
          why[g] = "no collision-free motion from the start to its nearest roadmap vertices";
        } else if (reached_candidates == 0) {
          why[g] = "the " + std::to_string(gcand[g].size()) +
                   " roadmap vertices near the goal are not connected to the start";
        } else {
          why[g] = "no collision-free motion to the goal from the " +
                   std::to_string(reached_candidates) + " nearest reached roadmap vertices";
        }
      }
      // Lazy checks: per goal, the cheapest option first; goals in parallel (each goal touches
      // only its own slots).
      parallelFor(goals.size(), cfg.num_threads, [&](size_t g) {
        has_choice[g] = 0;
        const RobotPose& goal = goals[g];
        // The k_neighbors nearest are always tried; farther vertices (a longer, straighter last
        // segment) until goal_connection_checks of them failed.
        size_t failed_far = 0;
        for (const Option& o : options[g]) {
          const bool far = o.rank >= cfg.k_neighbors;
          if (far && failed_far >= cfg.goal_connection_checks) continue;
          RobotPose from;
          double h_arrive;
          if (o.state == kNone) {
            from = start;
            h_arrive = planarDistance(ps, goal.position()) > kTinyMove
                           ? headingOf(ps.x(), ps.y(), goal.x, goal.y)
                           : start.yaw_rad;
          } else {
            const Eigen::Vector3d& pv = vertices[o.vertex].p;
            h_arrive = headingOf(pv.x(), pv.y(), goal.x, goal.y);
            // The yaw sweep of the last segment depends on the incoming heading only for an
            // aerial robot whose body is not rotation-invariant.
            from = poseAt(pv, check_transitions ? stateHeading(o.state, sa) : h_arrive);
          }
          const uint32_t key_state = check_transitions ? o.state : kNone;
          const uint64_t key = (static_cast<uint64_t>(key_state) << 32) | o.vertex;
          auto& cache = goal_motion_cache[g];
          auto it = cache.find(key);
          char valid;
          if (it != cache.end()) {
            valid = it->second;
          } else {
            RobotPose to = goal;
            to.yaw_rad = h_arrive;
            valid = (oracle.isMotionValid(from, to) &&
                     turnValid(oracle, goal.position(), h_arrive, goal.yaw_rad))
                        ? 1
                        : 0;
            cache.emplace(key, valid);
          }
          if (valid) {
            chosen[g] = o;
            has_choice[g] = 1;
            return;
          }
          if (far) ++failed_far;
        }
      });
      if (!check_transitions) break;
      // Aerial box: check each transition of the chosen paths with its real yaw sweep; ban the
      // blocked ones and search again.
      bool banned_more = false;
      for (size_t g = 0; g < goals.size(); ++g) {
        if (!has_choice[g] || chosen[g].state == kNone) continue;
        for (uint32_t s = chosen[g].state; search.parent[s] != kNone; s = search.parent[s]) {
          const uint32_t p = search.parent[s];
          const uint64_t key = (static_cast<uint64_t>(p) << 32) | s;
          auto it = transition_cache.find(key);
          char valid;
          if (it != transition_cache.end()) {
            valid = it->second;
          } else {
            const uint32_t u = stateTarget(p, sa);
            const uint32_t w = stateTarget(s, sa);
            valid = oracle.isMotionValid(poseAt(vertices[u].p, stateHeading(p, sa)),
                                         poseAt(vertices[w].p, stateHeading(s, sa)))
                        ? 1
                        : 0;
            transition_cache.emplace(key, valid);
          }
          if (!valid && banned.insert(key).second) banned_more = true;
        }
      }
      if (!banned_more) break;
      if (round + 1 == kMaxTransitionRounds) {
        // Out of rounds: goals whose path still has a blocked transition are not reached.
        for (size_t g = 0; g < goals.size(); ++g) {
          if (!has_choice[g] || chosen[g].state == kNone) continue;
          for (uint32_t s = chosen[g].state; search.parent[s] != kNone; s = search.parent[s]) {
            if (banned.count((static_cast<uint64_t>(search.parent[s]) << 32) | s)) {
              has_choice[g] = 0;
              why[g] = "the yaw sweep of every path found collides (aerial box body)";
              break;
            }
          }
        }
        break;
      }
    }

    for (size_t g = 0; g < goals.size(); ++g) {
      if (!goal_ok[g]) continue;
      TravelResult& r = out[g];
      if (!has_choice[g]) {
        r.status = ReachStatus::kNoConnection;
        r.reason = why[g];
        continue;
      }
      const Option& o = chosen[g];
      std::vector<uint32_t> chain;
      if (o.state != kNone) {
        for (uint32_t s = o.state; s != kNone; s = search.parent[s]) chain.push_back(s);
      }
      Waypoints wp;
      wp.reserve(chain.size() + 2);
      wp.push_back(start);
      for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
        wp.push_back(poseAt(vertices[stateTarget(*it, sa)].p, stateHeading(*it, sa)));
      }
      wp.push_back(goals[g]);
      r.status = ReachStatus::kReached;
      r.duration_s = o.cost_s;
      r.length_m = pathLength(wp);
      r.waypoints = std::move(wp);
    }
    return out;
  }

  // --- paths ---

  /// Moves `cur` (its yaw: the heading it has when it leaves) to waypoint `b` under the motion
  /// model; false when that motion collides.
  bool advance(const ValidityOracle& oracle, RobotPose& cur, const RobotPose& b) const {
    const double d_xy = std::hypot(b.x - cur.x, b.y - cur.y);
    if (robot.kind == RobotKind::kGround) {
      if (d_xy <= kTinyMove) return true;  // no motion (a final turn is checked separately)
      const RobotPose next(b.x, b.y, cur.z, headingOf(cur.x, cur.y, b.x, b.y));
      if (!oracle.isMotionValid(cur, next)) return false;
      cur = next;
      return true;
    }
    if (d_xy <= kTinyMove && std::abs(b.z - cur.z) <= kTinyMove) return true;
    const double h = d_xy > kTinyMove ? headingOf(cur.x, cur.y, b.x, b.y) : cur.yaw_rad;
    const RobotPose next(b.x, b.y, b.z, h);
    if (!oracle.isMotionValid(cur, next)) return false;
    cur = next;
    return true;
  }

  /// The pose the robot has when it leaves wp[j] (pathDuration's heading rule).
  [[nodiscard]] RobotPose leavingPose(const Waypoints& wp, size_t j) const {
    double yaw = wp[0].yaw_rad;
    for (size_t i = 1; i <= j; ++i) {
      if (std::hypot(wp[i].x - wp[i - 1].x, wp[i].y - wp[i - 1].y) > kTinyMove) {
        yaw = headingOf(wp[i - 1].x, wp[i - 1].y, wp[i].x, wp[i].y);
      }
    }
    const double z = robot.kind == RobotKind::kGround ? wp[0].z : wp[j].z;
    return RobotPose(wp[j].x, wp[j].y, z, yaw);
  }

  bool pathValid(const ValidityOracle& oracle, const Waypoints& wp) const {
    if (wp.empty()) return false;
    for (const RobotPose& p : wp) {
      if (!p.isFinite()) return false;
    }
    if (!oracle.isValid(wp.front())) return false;
    RobotPose cur = wp.front();
    for (size_t i = 1; i < wp.size(); ++i) {
      if (!advance(oracle, cur, wp[i])) return false;
    }
    return turnValid(oracle, cur.position(), cur.yaw_rad, wp.back().yaw_rad);
  }

  /// Deterministic greedy pass on the duration itself (turns included): drop a waypoint when the
  /// path without it is faster and its changed motions are valid.
  Waypoints dropVertices(const ValidityOracle& oracle, Waypoints wp) const {
    bool changed = true;
    while (changed) {
      changed = false;
      for (size_t i = 1; i + 1 < wp.size();) {
        Waypoints trial = wp;
        trial.erase(trial.begin() + static_cast<std::ptrdiff_t>(i));
        bool ok = pathDuration(robot, trial) < pathDuration(robot, wp);
        if (ok) {
          // Changed: the motion into trial[i], and what follows it with its new incoming heading
          // (its turn, or the yaw sweep of an aerial box); rotation-invariant bodies do not care
          // about the heading, so only the new segment is checked for them.
          RobotPose cur = leavingPose(trial, i - 1);
          ok = advance(oracle, cur, trial[i]);
          if (ok && i + 1 < trial.size() && !rotation_invariant) {
            ok = advance(oracle, cur, trial[i + 1]);
          } else if (ok && i + 1 == trial.size()) {
            ok = turnValid(oracle, cur.position(), cur.yaw_rad, trial.back().yaw_rad);
          }
        }
        if (ok) {
          wp = std::move(trial);
          changed = true;
        } else {
          ++i;
        }
      }
    }
    return wp;
  }

  Waypoints fromOmpl(const og::PathGeometric& pg, const Waypoints& input) const {
    Waypoints wp;
    const size_t n = pg.getStateCount();
    wp.reserve(n);
    wp.push_back(input.front());
    for (size_t i = 1; i + 1 < n; ++i) {
      RobotPose p = poseOfState(pg.getState(i), robot.kind, input.front().z);
      const RobotPose& prev = wp.back();
      if (std::hypot(p.x - prev.x, p.y - prev.y) > kTinyMove) {
        p.yaw_rad = headingOf(prev.x, prev.y, p.x, p.y);
      }
      wp.push_back(p);
    }
    wp.push_back(input.back());
    return wp;
  }

  Waypoints simplify(const ValidityOracle& oracle, const Waypoints& path) const {
    if (path.size() < 3 || !pathValid(oracle, path)) return path;
    const bool ground = robot.kind == RobotKind::kGround;
    Waypoints best = path;
    double best_s = pathDuration(robot, path);
    auto consider = [&](const Waypoints& wp) {
      const double d = pathDuration(robot, wp);
      if (d < best_s && pathValid(oracle, wp)) {
        best = wp;
        best_s = d;
      }
    };

    // OMPL space covering the bounds and the path.
    Eigen::AlignedBox3d box = cfg.bounds;
    for (const RobotPose& p : path) box.extend(p.position());
    box.min() -= Eigen::Vector3d::Constant(1.0);
    box.max() += Eigen::Vector3d::Constant(1.0);
    ob::StateSpacePtr space;
    if (ground) {
      auto se2 = std::make_shared<ob::SE2StateSpace>();
      ob::RealVectorBounds b(2);
      b.setLow(0, box.min().x());
      b.setHigh(0, box.max().x());
      b.setLow(1, box.min().y());
      b.setHigh(1, box.max().y());
      se2->setBounds(b);
      space = se2;
    } else {
      auto r3 = std::make_shared<ob::RealVectorStateSpace>(3);
      ob::RealVectorBounds b(3);
      for (int i = 0; i < 3; ++i) {
        b.setLow(i, box.min()[i]);
        b.setHigh(i, box.max()[i]);
      }
      r3->setBounds(b);
      auto compound = std::make_shared<ob::CompoundStateSpace>();
      compound->addSubspace(r3, 1.0);
      compound->addSubspace(std::make_shared<ob::SO2StateSpace>(), 0.0);
      space = compound;
    }
    // The heading follows the direction of travel: yaw must not count in distances.
    if (ground) space->as<ob::CompoundStateSpace>()->setSubspaceWeight(1, 0.0);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker(
        std::make_shared<OracleValidityChecker>(si, oracle, robot.kind, path.front().z));
    si->setMotionValidator(
        std::make_shared<OracleMotionValidator>(si, oracle, robot.kind, path.front().z));
    si->setup();
    og::PathGeometric pg(si);
    for (const RobotPose& p : path) {
      ob::State* s = si->allocState();
      setState(s, robot.kind, p);
      pg.append(s);
      si->freeState(s);
    }
    const auto seed = static_cast<std::uint_fast32_t>((cfg.seed ^ (cfg.seed >> 32)) | 1u);
    SeededSimplifier simplifier(si, seed);
    og::PathGeometric shortened(pg);
    simplifier.reduceVertices(shortened);
    simplifier.shortcutPath(shortened);
    simplifier.reduceVertices(shortened);
    const Waypoints ompl_wp = fromOmpl(shortened, path);
    consider(ompl_wp);
    // OMPL shortens length; a last greedy pass on the duration removes corners whose turns cost
    // more than they save.
    consider(dropVertices(oracle, best));
    return best;
  }
};

// ------------------------------------------------------------------------------------------------

Roadmap::Roadmap(const RobotModel& robot, RoadmapConfig config)
    : impl_(std::make_unique<Impl>(robot, std::move(config))) {}
Roadmap::~Roadmap() = default;
Roadmap::Roadmap(Roadmap&&) noexcept = default;
Roadmap& Roadmap::operator=(Roadmap&&) noexcept = default;

GrowStats Roadmap::grow(const ValidityOracle& oracle, size_t samples,
                        const std::vector<Eigen::AlignedBox3d>* focus) {
  return impl_->grow(oracle, samples, focus);
}

GrowStats Roadmap::growStep(const ValidityOracle& oracle,
                            const std::vector<Eigen::AlignedBox3d>* focus) {
  const size_t n = impl_->grown_once ? impl_->cfg.samples_per_step : impl_->cfg.initial_samples;
  return impl_->grow(oracle, n, focus);
}

size_t Roadmap::invalidate(const ValidityOracle& oracle,
                           const std::vector<Eigen::AlignedBox3d>& changed) {
  return impl_->invalidate(oracle, changed);
}

std::vector<TravelResult> Roadmap::travelTimes(const ValidityOracle& oracle, const RobotPose& start,
                                               const std::vector<RobotPose>& goals) const {
  return impl_->travelTimes(oracle, start, goals);
}

Waypoints Roadmap::simplify(const ValidityOracle& oracle, const Waypoints& path) const {
  return impl_->simplify(oracle, path);
}

bool Roadmap::pathValid(const ValidityOracle& oracle, const Waypoints& path) const {
  return impl_->pathValid(oracle, path);
}

size_t Roadmap::numVertices() const { return impl_->live_vertices; }
size_t Roadmap::numEdges() const { return impl_->live_edges; }

std::vector<Eigen::Vector3d> Roadmap::vertexPositions() const {
  std::vector<Eigen::Vector3d> out;
  out.reserve(impl_->live_vertices);
  for (const auto& v : impl_->vertices) {
    if (v.alive) out.push_back(v.p);
  }
  return out;
}

std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> Roadmap::edgeSegments() const {
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> out;
  out.reserve(impl_->live_edges);
  for (const auto& e : impl_->edges) {
    if (e.alive) out.emplace_back(impl_->vertices[e.a].p, impl_->vertices[e.b].p);
  }
  return out;
}

const RobotModel& Roadmap::robot() const { return impl_->robot; }
const RoadmapConfig& Roadmap::config() const { return impl_->cfg; }

}  // namespace csqmi::planning
