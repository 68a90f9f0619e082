#include "csqmi/planning/planner.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "csqmi/internal/constants.hpp"
#include "csqmi/core/error.hpp"

namespace csqmi::planning {

namespace {
using internal::kPi;
}  // namespace

std::vector<TimedPose> sensingPoses(const RobotModel& robot, const Waypoints& path,
                                    double spacing_m, double turn_deg) {
  // A spacing of 0 (or below) never advanced the loop below: it appended poses forever. Below a
  // millimetre the output would be millions of poses per metre.
  if (!(std::isfinite(spacing_m) && spacing_m >= 1e-3)) {
    throw InvalidArgument("sensingPoses: spacing_m must be finite and at least 0.001 m (got " +
                          std::to_string(spacing_m) + ")");
  }
  if (!(turn_deg > 0.0)) {
    throw InvalidArgument("sensingPoses: turn_deg must be positive (got " +
                          std::to_string(turn_deg) + ")");
  }
  for (const RobotPose& p : path) {
    if (!p.isFinite()) throw InvalidArgument("sensingPoses: a waypoint is not finite");
  }
  std::vector<TimedPose> out;
  if (path.size() < 2) {
    if (!path.empty()) out.push_back({0.0, path.back()});
    return out;
  }
  const double turn_rad = turn_deg * kPi / 180.0;
  const std::vector<TimedPose> rows = timedPath(robot, path, 0.05);
  double dist = 0.0;                            // travelled since the last sensing pose
  double last_yaw = rows.front().pose.yaw_rad;  // heading at the last sensing pose
  for (size_t i = 1; i < rows.size(); ++i) {
    const TimedPose& a = rows[i - 1];
    const TimedPose& b = rows[i];
    const double seg = (b.pose.position() - a.pose.position()).norm();
    // One every `spacing_m` of travel (interpolated inside straight segments).
    double walked = 0.0;
    while (seg > 0.0 && dist + (seg - walked) >= spacing_m) {
      walked += spacing_m - dist;
      const double f = walked / seg;
      TimedPose p;
      p.t_s = a.t_s + f * (b.t_s - a.t_s);
      p.pose.x = a.pose.x + f * (b.pose.x - a.pose.x);
      p.pose.y = a.pose.y + f * (b.pose.y - a.pose.y);
      p.pose.z = a.pose.z + f * (b.pose.z - a.pose.z);
      p.pose.yaw_rad = wrapAngle(a.pose.yaw_rad + f * angleDiff(a.pose.yaw_rad, b.pose.yaw_rad));
      out.push_back(p);
      last_yaw = p.pose.yaw_rad;
      dist = 0.0;
    }
    dist += seg - walked;
    // ... or when the heading has changed by turn_deg since the last one.
    if (std::abs(angleDiff(last_yaw, b.pose.yaw_rad)) >= turn_rad - 1e-12) {
      out.push_back(b);
      last_yaw = b.pose.yaw_rad;
      dist = 0.0;
    }
  }
  const TimedPose& goal = rows.back();
  const bool have_goal = !out.empty() && std::abs(out.back().t_s - goal.t_s) < 1e-9;
  if (!have_goal) out.push_back(goal);
  return out;
}

double sensingCeilingM(const RobotModel& robot, const information::SensorModel& sensor,
                       double ground_z_m, double range_m) {
  if (!(std::isfinite(range_m) && range_m >= 0.0)) {
    throw InvalidArgument("sensingCeilingM: range_m must be finite and >= 0 (got " +
                          std::to_string(range_m) + ")");
  }
  if (sensor.S_directions.empty()) sensor.validate();  // names S_directions
  const SensorPose S = robot.sensorPose(RobotPose(0.0, 0.0, ground_z_m, 0.0));
  const Eigen::Matrix3d R = S.T_W_S().rotation();
  double up = -1.0;  // sine of the steepest beam (upward when > 0)
  for (const Eigen::Vector3d& d : sensor.S_directions) up = std::max(up, (R * d.normalized()).z());
  // The beams are sector centres: allow half a sector more (half the smallest elevation step
  // between beam rows in the sensor frame; nothing for a planar fan).
  std::vector<double> el;
  for (const Eigen::Vector3d& d : sensor.S_directions)
    el.push_back(std::asin(std::clamp(d.normalized().z(), -1.0, 1.0)));
  std::sort(el.begin(), el.end());
  double step = 0.0;
  for (size_t i = 1; i < el.size(); ++i) {
    const double g = el[i] - el[i - 1];
    if (g > 1e-6 && (step == 0.0 || g < step)) step = g;
  }
  const double a = std::asin(std::min(1.0, up)) + 0.5 * step;
  up = std::sin(std::min(0.5 * kPi, a));
  if (!(up > 0.0)) up = 0.0;
  return S.position().z() + up * range_m;
}

}  // namespace csqmi::planning
