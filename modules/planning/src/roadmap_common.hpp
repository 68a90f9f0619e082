#pragma once
/// @file Constants, small geometry helpers and the parallel loop shared by the roadmap's
/// translation units (roadmap.hpp describes the roadmap; roadmap.cpp lists its parts).
/// Private to modules/planning/src.
#include <omp.h>

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <limits>

#include "csqmi/internal/constants.hpp"
#include "csqmi/internal/threads.hpp"
#include "csqmi/planning/robot.hpp"

namespace csqmi::planning::roadmap_detail {

using internal::kPi;
inline constexpr double kInf = std::numeric_limits<double>::infinity();
/// No vertex, arc or search state (also: the id of a query point in the nearest-neighbour index).
inline constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
/// Below this planar distance a segment is a pure turn (robot.cpp's kTinyMove: same rule, so the
/// graph's costs are exactly pathDuration's).
inline constexpr double kTinyMove = 1e-9;
/// Starts and goals of a ground robot must sit at the roadmap's base height within this.
inline constexpr double kGroundZTolerance_m = 1e-3;

/// Heading of travel from (ax, ay) to (bx, by).
inline double headingOf(double ax, double ay, double bx, double by) {
  // Same expression as robot.cpp's headingOf, so headings match pathDuration bit for bit.
  return std::atan2(by - ay, bx - ax);
}
/// Distance in the xy plane.
inline double planarDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::hypot(b.x() - a.x(), b.y() - a.y());
}
/// The base pose at position `p` with yaw `yaw`.
inline RobotPose poseAt(const Eigen::Vector3d& p, double yaw) {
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

/// RoadmapConfig::num_threads as a team size: 0 = every core the process may use
/// (omp_get_max_threads(), i.e. OMP_NUM_THREADS or the CPUs of the affinity mask), N = N.
inline int roadmapThreads(size_t num_threads) {
  return static_cast<int>(internal::resolveThreads(static_cast<unsigned>(num_threads)));
}

/// Runs f(i) for i in [0, n) on OpenMP's thread pool, which persists across calls (no threads are
/// started per call), with `num_threads` as RoadmapConfig::num_threads means it. f writes only its
/// own slot, so results do not depend on the schedule. The first exception caught is rethrown
/// after the loop (the remaining iterations are skipped).
template <class F>
void parallelFor(size_t n, size_t num_threads, F&& f) {
  const int threads = roadmapThreads(num_threads);
  if (threads <= 1 || n <= 1) {
    for (size_t i = 0; i < n; ++i) f(i);
    return;
  }
  // The team is not shrunk to n: libgomp ends surplus pool threads when a team gets smaller, and
  // would start them again at the next larger one.
  std::exception_ptr error;
  std::atomic<bool> failed{false};
  const auto count = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(dynamic) num_threads(threads)
  for (std::ptrdiff_t i = 0; i < count; ++i) {
    if (failed.load(std::memory_order_relaxed)) continue;
    try {
      f(static_cast<size_t>(i));
    } catch (...) {
#pragma omp critical(csqmi_roadmap_parallel_for)
      {
        if (!error) error = std::current_exception();
      }
      failed.store(true, std::memory_order_relaxed);
    }
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace csqmi::planning::roadmap_detail
