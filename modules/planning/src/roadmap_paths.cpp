#include "roadmap_paths.hpp"

#include <cmath>
#include <cstddef>
#include <utility>

#include "roadmap_common.hpp"

namespace csqmi::planning::roadmap_detail {

bool advance(const RoadmapContext& ctx, const ValidityOracle& oracle, RobotPose& cur,
             const RobotPose& b) {
  const double d_xy = std::hypot(b.x - cur.x, b.y - cur.y);
  if (ctx.ground()) {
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

RobotPose leavingPose(const RoadmapContext& ctx, const Waypoints& wp, size_t j) {
  double yaw = wp[0].yaw_rad;
  for (size_t i = 1; i <= j; ++i) {
    if (std::hypot(wp[i].x - wp[i - 1].x, wp[i].y - wp[i - 1].y) > kTinyMove) {
      yaw = headingOf(wp[i - 1].x, wp[i - 1].y, wp[i].x, wp[i].y);
    }
  }
  const double z = ctx.ground() ? wp[0].z : wp[j].z;
  return RobotPose(wp[j].x, wp[j].y, z, yaw);
}

bool pathValid(const RoadmapContext& ctx, const ValidityOracle& oracle, const Waypoints& wp) {
  if (wp.empty()) return false;
  for (const RobotPose& p : wp) {
    if (!p.isFinite()) return false;
  }
  if (!oracle.isValid(wp.front())) return false;
  RobotPose cur = wp.front();
  for (size_t i = 1; i < wp.size(); ++i) {
    if (!advance(ctx, oracle, cur, wp[i])) return false;
  }
  return ctx.body.turnValid(oracle, cur.position(), cur.yaw_rad, wp.back().yaw_rad);
}

namespace {

/// The motions that change when waypoint i is dropped are valid: the motion into trial[i] and
/// what follows it with its new incoming heading (its turn, or the yaw sweep of an aerial box);
/// rotation-invariant bodies do not care about the heading, so only the new segment is checked
/// for them.
bool dropValid(const RoadmapContext& ctx, const ValidityOracle& oracle, const Waypoints& trial,
               size_t i) {
  RobotPose cur = leavingPose(ctx, trial, i - 1);
  bool ok = advance(ctx, oracle, cur, trial[i]);
  if (ok && i + 1 < trial.size() && !ctx.body.rotationInvariant()) {
    ok = advance(ctx, oracle, cur, trial[i + 1]);
  } else if (ok && i + 1 == trial.size()) {
    ok = ctx.body.turnValid(oracle, cur.position(), cur.yaw_rad, trial.back().yaw_rad);
  }
  return ok;
}

}  // namespace

Waypoints dropVertices(const RoadmapContext& ctx, const ValidityOracle& oracle, Waypoints wp) {
  bool changed = true;
  while (changed) {
    changed = false;
    for (size_t i = 1; i + 1 < wp.size();) {
      Waypoints trial = wp;
      trial.erase(trial.begin() + static_cast<std::ptrdiff_t>(i));
      const bool ok = pathDuration(ctx.robot, trial) < pathDuration(ctx.robot, wp) &&
                      dropValid(ctx, oracle, trial, i);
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

}  // namespace csqmi::planning::roadmap_detail
