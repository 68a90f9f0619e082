// The collision checker itself: FreeVolume, single poses and the continuous motions. The body
// shapes (collision_shape.hpp), the map side of a query (obstacle_lookup.hpp) and FCL's
// narrowphase (fcl_body.hpp) live in their own files.
#include "csqmi/planning/collision.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include "collision_shape.hpp"
#include "csqmi/core/error.hpp"
#include "csqmi/core/validate.hpp"
#include "fcl_body.hpp"
#include "obstacle_lookup.hpp"

namespace csqmi::planning {

namespace {

using collision_detail::capsule;
using collision_detail::FclBody;
using collision_detail::footprintDistance;
using collision_detail::KeyRange;
using collision_detail::keyRangeOf;
using collision_detail::Kind;
using collision_detail::placeBody;
using collision_detail::Query;
using collision_detail::rotationRadius;
using collision_detail::roundDistance;
using collision_detail::Shape;
using collision_detail::shapeBounds;
using collision_detail::shapeCollides;
using mapping::VoxelKey;

// FreeVolume::addBody adds the cells within this distance of the body: more than the checker's
// slack plus FCL's rounding, so the checker never reports a cell of the robot's own start.
constexpr double kFreeVolumeSlack_m = 1e-5;
// A motion whose refinement needs more body checks than this is answered invalid (it grazes an
// obstacle at a clearance of micrometres over a long stretch).
constexpr int kMaxMotionChecks = 65536;
// Exact ground sweeps are cut into pieces this long so that their bounding boxes stay tight.
constexpr double kSweepChunk_m = 1.0;
// Below this planar distance a ground motion is a pure turn (robot.cpp's kTinyMove).
constexpr double kTinyMove_m = 1e-9;

bool isFinitePose(const RobotPose& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(p.yaw_rad);
}

/// The continuous motion pose(t) = p0 + t (p1 - p0), yaw0 + t dyaw, t in [0, 1], endpoints
/// excluded (the caller checks them): pieces over which no body point travels more than `step`,
/// each checked as the body at its midpoint inflated by the farthest any point gets from there
/// (horizontally: planar translation plus arc at the rotation radius; vertically: the climb, so a
/// planar motion is not inflated into the floor); a piece that touches an obstacle is halved
/// until a pose collides or the inflation is below the tie tolerance.
bool sweepFree(const Query& q, const RobotModel& robot, const RobotPose& p0,
               const Eigen::Vector3d& dp, double dyaw, double step, int* checks) {
  const double travel_h = dp.head<2>().norm() + rotationRadius(robot) * std::abs(dyaw);
  const double travel_v = std::abs(dp.z());
  const double travel = travel_h + travel_v;
  if (!(travel > 1e-12)) return true;
  if (dp.norm() <= kTinyMove_m && rotationRadius(robot) > 0.0) {
    // A turn on the spot sweeps a part of the disc of the farthest corner: when the disc (a
    // cylinder over the body's height) is free, so is the whole turn.
    Shape disc = placeBody(robot, p0);
    disc.kind = Kind::kCylinder;
    disc.r = rotationRadius(robot);
    if (!shapeCollides(q, disc, nullptr)) return true;
  }
  auto poseAt = [&](double t) {
    return RobotPose(p0.x + t * dp.x(), p0.y + t * dp.y(), p0.z + t * dp.z(),
                     p0.yaw_rad + t * dyaw);
  };
  const auto pieces = static_cast<int64_t>(std::ceil(travel / step));
  struct Piece {
    double t0, t1;
  };
  std::array<Piece, 128> stack;
  for (int64_t i = 0; i < pieces; ++i) {
    int top = 0;
    stack[top++] = {static_cast<double>(i) / pieces, static_cast<double>(i + 1) / pieces};
    while (top > 0) {
      const Piece p = stack[--top];
      const double tm = 0.5 * (p.t0 + p.t1);
      const double reach_h = 0.5 * travel_h * (p.t1 - p.t0);
      const double reach_v = 0.5 * travel_v * (p.t1 - p.t0);
      const double reach = std::hypot(reach_h, reach_v);
      if (++*checks > kMaxMotionChecks) return false;
      const RobotPose pm = poseAt(tm);
      if (!shapeCollides(q, placeBody(robot, pm, reach_h, reach_v), nullptr)) continue;
      if (shapeCollides(q, placeBody(robot, pm), nullptr)) return false;
      if (reach <= kCollisionTieTolerance_m) continue;  // any contact in here is a tie
      if (top + 2 > static_cast<int>(stack.size())) return false;
      stack[top++] = {tm, p.t1};
      stack[top++] = {p.t0, tm};
    }
  }
  return true;
}

/// A sphere body moving from a to b: its exact sweep is a capsule (cut into pieces so that their
/// bounding boxes stay tight; the yaw does not move a sphere).
bool sphereSweepFree(const Query& q, const RobotModel& robot, const RobotPose& a,
                     const RobotPose& b) {
  const Eigen::Vector3d pa = a.position(), d = b.position() - a.position();
  const double r = placeBody(robot, a).r;
  const auto chunks = static_cast<int64_t>(std::max(1.0, std::ceil(d.norm() / kSweepChunk_m)));
  for (int64_t i = 0; i < chunks; ++i) {
    const Eigen::Vector3d p0 = pa + d * (static_cast<double>(i) / chunks);
    const Eigen::Vector3d p1 = pa + d * (static_cast<double>(i + 1) / chunks);
    if (shapeCollides(q, capsule(p0, p1, r), nullptr)) return false;
  }
  return true;
}

/// Ground drive from (a.x, a.y) to (b.x, b.y) at height z with heading `h` (the direction of
/// travel): its exact swept volume. A box moving along its own x axis sweeps a longer box; a
/// cylinder sweeps a stadium prism = cylinder at each end plus a box between them.
bool groundDriveFree(const Query& q, const RobotModel& robot, const RobotPose& a,
                     const RobotPose& b, double h) {
  const double d = std::hypot(b.x - a.x, b.y - a.y);
  const double ux = (b.x - a.x) / d, uy = (b.y - a.y) / d;
  const auto chunks = static_cast<int64_t>(std::max(1.0, std::ceil(d / kSweepChunk_m)));
  for (int64_t i = 0; i < chunks; ++i) {
    const double s0 = d * i / chunks, s1 = d * (i + 1) / chunks;
    const double sm = 0.5 * (s0 + s1);
    Shape s = placeBody(robot, RobotPose(a.x + sm * ux, a.y + sm * uy, a.z, h));
    if (s.kind == Kind::kBox) {
      s.hx += 0.5 * (s1 - s0);
    } else {  // cylinder: the rectangle between the two end discs
      s.kind = Kind::kBox;
      s.hx = 0.5 * (s1 - s0);
      s.hy = s.r;
    }
    if (shapeCollides(q, s, nullptr)) return false;
  }
  return true;  // the end cylinders are the endpoint poses, checked by the caller
}

}  // namespace

// ---------------------------------------------------------------------------------------------

const char* toString(CollisionStatus s) {
  switch (s) {
    case CollisionStatus::kFree:
      return "free";
    case CollisionStatus::kOccupied:
      return "occupied";
    case CollisionStatus::kUnknown:
      return "unknown";
  }
  return "?";
}

void CollisionConfig::validate() const {
  Validator v("CollisionConfig");
  v.check(std::isfinite(motion_step_fraction) && motion_step_fraction > 0.0 &&
              motion_step_fraction <= 1.0,
          "motion_step_fraction", "must lie in (0, 1]");
  v.throwIfInvalid();
}

// ---- FreeVolume ----

FreeVolume::FreeVolume(double resolution_m) : resolution_m_(resolution_m) {
  if (!(std::isfinite(resolution_m) && resolution_m > 0.0)) {
    std::ostringstream os;
    os << "FreeVolume: resolution_m must be positive and finite (got " << resolution_m << ")";
    throw InvalidArgument(os.str());
  }
}

void FreeVolume::addCell(const mapping::VoxelKey& k) {
  if (!mapping::isValidKey(k)) {
    std::ostringstream os;
    os << "FreeVolume::addCell: key (" << k.x << ", " << k.y << ", " << k.z
       << ") is outside the key range";
    throw OutOfRange(os.str());
  }
  const uint64_t bk = mapping::packBlockKey(mapping::blockOf(k));
  auto it = blocks_.find(bk);
  if (it == blocks_.end()) it = blocks_.emplace(bk, BlockMask{}).first;
  const int cell = mapping::cellIndexInBlock(k);
  uint64_t& word = it->second[cell >> 6];
  const uint64_t bit = uint64_t{1} << (cell & 63);
  if ((word & bit) == 0) {
    word |= bit;
    ++size_;
  }
}

bool FreeVolume::contains(const mapping::VoxelKey& k) const {
  if (!mapping::isValidKey(k)) return false;
  const BlockMask* m = findBlock(mapping::packBlockKey(mapping::blockOf(k)));
  if (m == nullptr) return false;
  const int cell = mapping::cellIndexInBlock(k);
  return (((*m)[cell >> 6] >> (cell & 63)) & 1u) != 0;
}

const FreeVolume::BlockMask* FreeVolume::findBlock(uint64_t packed_block_key) const {
  const auto it = blocks_.find(packed_block_key);
  return it == blocks_.end() ? nullptr : &it->second;
}

void FreeVolume::clear() {
  blocks_.clear();
  size_ = 0;
}

void FreeVolume::addBody(const RobotModel& robot, const RobotPose& pose) {
  robot.validate();
  if (!isFinitePose(pose)) throw InvalidArgument("FreeVolume::addBody: the pose is not finite");
  const Shape s = placeBody(robot, pose, kFreeVolumeSlack_m, kFreeVolumeSlack_m);
  const double res = resolution_m_, half = 0.5 * res;
  KeyRange range = keyRangeOf(shapeBounds(s), 1.0 / res);
  if (!range.insideKeyLimits()) {
    throw OutOfRange("FreeVolume::addBody: the body reaches outside the key range");
  }
  const FclBody body(s);
  // The same classification as the checker: centre inside = overlap, farther than the half
  // diagonal = none, FCL for the shell in between.
  for (auto z = static_cast<int32_t>(range.lo[2]); z <= range.hi[2]; ++z)
    for (auto y = static_cast<int32_t>(range.lo[1]); y <= range.hi[1]; ++y)
      for (auto x = static_cast<int32_t>(range.lo[0]); x <= range.hi[0]; ++x) {
        const double px = (x + 0.5) * res, py = (y + 0.5) * res, pz = (z + 0.5) * res;
        double d, outer;
        Eigen::Vector3d lo(x * res, y * res, z * res), hi = lo + Eigen::Vector3d::Constant(res);
        if (s.isPrism()) {
          d = footprintDistance(s, px, py);
          outer = half * std::sqrt(2.0) + kCollisionTieTolerance_m;
          // z overlap holds for every cell of the range: test the column square in 2D.
          lo.z() = s.cz - 0.5 * s.hz;
          hi.z() = s.cz + 0.5 * s.hz;
        } else {
          d = roundDistance(s, px, py, pz);
          outer = half * std::sqrt(3.0) + kCollisionTieTolerance_m;
        }
        if (d > outer) continue;
        if (d <= 0.0 || body.intersects(lo, hi)) addCell(VoxelKey(x, y, z));
      }
}

// ---- CollisionChecker ----

CollisionChecker::CollisionChecker(const mapping::OccupancyMap& map, const RobotModel& robot,
                                   CollisionConfig config, const FreeVolume* free_volume)
    : map_(map), robot_(robot), config_(config), free_volume_(free_volume) {
  robot_.validate();
  config_.validate();
  if (free_volume_ != nullptr &&
      std::abs(free_volume_->resolution() - map_.resolution()) > 1e-12 * map_.resolution()) {
    std::ostringstream os;
    os << "CollisionChecker: the free volume's resolution " << free_volume_->resolution()
       << " m differs from the map's " << map_.resolution() << " m";
    throw InvalidArgument(os.str());
  }
}

CollisionReport CollisionChecker::check(const RobotPose& pose) const {
  if (!isFinitePose(pose)) throw InvalidArgument("CollisionChecker::check: the pose is not finite");
  const Query q{map_, free_volume_, config_.unknown_is_obstacle, map_.resolution(),
                1.0 / map_.resolution()};
  CollisionReport report;
  if (!shapeCollides(q, placeBody(robot_, pose), &report)) return {};
  return report;
}

bool CollisionChecker::isValid(const RobotPose& pose) const {
  if (!isFinitePose(pose)) return false;
  const Query q{map_, free_volume_, config_.unknown_is_obstacle, map_.resolution(),
                1.0 / map_.resolution()};
  return !shapeCollides(q, placeBody(robot_, pose), nullptr);
}

bool CollisionChecker::isMotionValid(const RobotPose& a, const RobotPose& b) const {
  if (!isFinitePose(a) || !isFinitePose(b)) return false;
  const Query q{map_, free_volume_, config_.unknown_is_obstacle, map_.resolution(),
                1.0 / map_.resolution()};
  const double step = config_.motion_step_fraction * map_.resolution();
  auto poseFree = [&](const RobotPose& p) {
    return !shapeCollides(q, placeBody(robot_, p), nullptr);
  };
  int checks = 0;
  const double d_xy = std::hypot(b.x - a.x, b.y - a.y);
  if (robot_.kind == RobotKind::kGround && d_xy > kTinyMove_m) {
    // Turn in place to face b, then drive straight keeping that heading (robot.hpp).
    const double h = std::atan2(b.y - a.y, b.x - a.x);
    const RobotPose end(b.x, b.y, b.z, h);
    if (!poseFree(a) || !poseFree(end)) return false;
    if (!sweepFree(q, robot_, a, Eigen::Vector3d::Zero(), angleDiff(a.yaw_rad, h), step, &checks))
      return false;
    const RobotPose start(a.x, a.y, a.z, h);
    if (std::abs(b.z - a.z) <= kTinyMove_m) return groundDriveFree(q, robot_, start, end, h);
    return sweepFree(q, robot_, start, end.position() - start.position(), 0.0, step, &checks);
  }
  // Aerial motion, or a ground turn on the spot: position linear, yaw along the shortest arc.
  if (!poseFree(a) || !poseFree(b)) return false;
  if (robot_.body.shape == BodyShape::kSphere) {
    if ((b.position() - a.position()).norm() <= kTinyMove_m) return true;
    return sphereSweepFree(q, robot_, a, b);
  }
  return sweepFree(q, robot_, a, b.position() - a.position(), angleDiff(a.yaw_rad, b.yaw_rad), step,
                   &checks);
}

Eigen::AlignedBox3d CollisionChecker::bodyBounds(const RobotPose& pose) const {
  return shapeBounds(placeBody(robot_, pose));
}

}  // namespace csqmi::planning
