// The roadmap's only translation unit that includes OMPL headers: the nearest-neighbour index
// (GNAT) behind roadmap_nn.hpp, and the adapters of simplify(): state conversion, the oracle
// behind OMPL's validity and motion interfaces, and a seeded PathSimplifier.
#include <ompl/base/MotionValidator.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/base/spaces/SO2StateSpace.h>
#include <ompl/datastructures/NearestNeighborsGNAT.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>

#include <cmath>
#include <memory>
#include <mutex>
#include <utility>

#include "roadmap_common.hpp"
#include "roadmap_nn.hpp"
#include "roadmap_paths.hpp"

namespace csqmi::planning::roadmap_detail {

namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

/// What the GNAT stores: a position and the vertex id (kNone for a query point).
struct NnPoint {
  double x = 0.0, y = 0.0, z = 0.0;
  uint32_t id = kNone;
  bool operator==(const NnPoint& o) const { return id == o.id; }
  bool operator!=(const NnPoint& o) const { return id != o.id; }
};

NnPoint nnPoint(const Eigen::Vector3d& p, uint32_t id) { return {p.x(), p.y(), p.z(), id}; }

std::vector<uint32_t> idsOf(const std::vector<NnPoint>& points) {
  std::vector<uint32_t> ids;
  ids.reserve(points.size());
  for (const NnPoint& q : points) ids.push_back(q.id);
  return ids;
}

}  // namespace

// --- nearest-neighbour index ---

struct VertexIndex::Impl {
  // GNAT's queries bump a mutable counter (not thread safe): queries take this lock.
  mutable std::mutex mutex;
  ompl::NearestNeighborsGNAT<NnPoint> gnat;
};

VertexIndex::VertexIndex() : impl_(std::make_unique<Impl>()) {
  impl_->gnat.setDistanceFunction([](const NnPoint& a, const NnPoint& b) {
    const double dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
    return std::sqrt(dx * dx + dy * dy + dz * dz);
  });
}
VertexIndex::~VertexIndex() = default;

void VertexIndex::add(const Eigen::Vector3d& p, uint32_t id) { impl_->gnat.add(nnPoint(p, id)); }

void VertexIndex::remove(const Eigen::Vector3d& p, uint32_t id) {
  impl_->gnat.remove(nnPoint(p, id));
}

size_t VertexIndex::size() const { return impl_->gnat.size(); }

std::vector<uint32_t> VertexIndex::nearestK(const Eigen::Vector3d& p, size_t k,
                                            uint32_t query_id) const {
  std::vector<NnPoint> out;
  std::lock_guard<std::mutex> lock(impl_->mutex);
  if (impl_->gnat.size() > 0) impl_->gnat.nearestK(nnPoint(p, query_id), k, out);
  return idsOf(out);
}

std::vector<uint32_t> VertexIndex::nearestR(const Eigen::Vector3d& p, double radius,
                                            uint32_t query_id) const {
  std::vector<NnPoint> out;
  std::lock_guard<std::mutex> lock(impl_->mutex);
  if (impl_->gnat.size() > 0) impl_->gnat.nearestR(nnPoint(p, query_id), radius, out);
  return idsOf(out);
}

// --- OMPL adapters for simplify(): the oracle behind OMPL's validity interfaces ---

namespace {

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

/// The OMPL state space of the robot over `box`: SE2 (ground) or R3 x SO2 (aerial). The heading
/// follows the direction of travel: yaw does not count in distances.
ob::StateSpacePtr makeSpace(RobotKind kind, const Eigen::AlignedBox3d& box) {
  if (kind == RobotKind::kGround) {
    auto se2 = std::make_shared<ob::SE2StateSpace>();
    ob::RealVectorBounds b(2);
    b.setLow(0, box.min().x());
    b.setHigh(0, box.max().x());
    b.setLow(1, box.min().y());
    b.setHigh(1, box.max().y());
    se2->setBounds(b);
    se2->setSubspaceWeight(1, 0.0);
    return se2;
  }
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
  return compound;
}

/// Back from OMPL: the input's first and last poses, the inner states with the heading of
/// arrival (the yaw OMPL carries is meaningless along the path).
Waypoints fromOmpl(RobotKind kind, const og::PathGeometric& pg, const Waypoints& input) {
  Waypoints wp;
  const size_t n = pg.getStateCount();
  wp.reserve(n);
  wp.push_back(input.front());
  for (size_t i = 1; i + 1 < n; ++i) {
    RobotPose p = poseOfState(pg.getState(i), kind, input.front().z);
    const RobotPose& prev = wp.back();
    if (std::hypot(p.x - prev.x, p.y - prev.y) > kTinyMove) {
      p.yaw_rad = headingOf(prev.x, prev.y, p.x, p.y);
    }
    wp.push_back(p);
  }
  wp.push_back(input.back());
  return wp;
}

/// OMPL's reduce vertices + shortcut + reduce vertices (seeded from RoadmapConfig::seed) on
/// `path`, in a space covering the bounds and the path.
Waypoints omplShortened(const RoadmapContext& ctx, const ValidityOracle& oracle,
                        const Waypoints& path) {
  const RobotKind kind = ctx.robot.kind;
  Eigen::AlignedBox3d box = ctx.cfg.bounds;
  for (const RobotPose& p : path) box.extend(p.position());
  box.min() -= Eigen::Vector3d::Constant(1.0);
  box.max() += Eigen::Vector3d::Constant(1.0);
  auto si = std::make_shared<ob::SpaceInformation>(makeSpace(kind, box));
  const double ground_z = path.front().z;
  si->setStateValidityChecker(std::make_shared<OracleValidityChecker>(si, oracle, kind, ground_z));
  si->setMotionValidator(std::make_shared<OracleMotionValidator>(si, oracle, kind, ground_z));
  si->setup();
  og::PathGeometric pg(si);
  for (const RobotPose& p : path) {
    ob::State* s = si->allocState();
    setState(s, kind, p);
    pg.append(s);
    si->freeState(s);
  }
  const uint64_t seed64 = ctx.cfg.seed;
  const auto seed = static_cast<std::uint_fast32_t>((seed64 ^ (seed64 >> 32)) | 1u);
  SeededSimplifier simplifier(si, seed);
  og::PathGeometric shortened(pg);
  simplifier.reduceVertices(shortened);
  simplifier.shortcutPath(shortened);
  simplifier.reduceVertices(shortened);
  return fromOmpl(kind, shortened, path);
}

}  // namespace

Waypoints simplifyPath(const RoadmapContext& ctx, const ValidityOracle& oracle,
                       const Waypoints& path) {
  if (path.size() < 3 || !pathValid(ctx, oracle, path)) return path;
  Waypoints best = path;
  double best_s = pathDuration(ctx.robot, path);
  auto consider = [&](const Waypoints& wp) {
    const double d = pathDuration(ctx.robot, wp);
    if (d < best_s && pathValid(ctx, oracle, wp)) {
      best = wp;
      best_s = d;
    }
  };
  consider(omplShortened(ctx, oracle, path));
  // OMPL shortens length; a last greedy pass on the duration removes corners whose turns cost
  // more than they save.
  consider(dropVertices(ctx, oracle, best));
  return best;
}

}  // namespace csqmi::planning::roadmap_detail
