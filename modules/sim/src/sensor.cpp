#include "csqmi/sim/sensor.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <sstream>

#include "csqmi/core/atomic_file.hpp"
#include "csqmi/core/error.hpp"
#include "csqmi/core/validate.hpp"
#include "csqmi/internal/constants.hpp"

#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "writeFramePcd copies floats as little-endian PCD binary data"
#endif

namespace csqmi::sim {

void SensorConfig::validate() const {
  Validator v("SensorConfig");
  v.check(width_px >= 1 && width_px <= 8192, "width_px", "must lie in 1..8192");
  v.check(height_px >= 1 && height_px <= 8192, "height_px", "must lie in 1..8192");
  v.requireOpenInterval(horizontal_fov_deg, 0.0, 180.0, "horizontal_fov_deg");
  v.requireOpenInterval(vertical_fov_deg, 0.0, 180.0, "vertical_fov_deg");
  v.requirePositive(rate_hz, "rate_hz");
  v.requireNonNegative(range_noise_sigma_m, "range_noise_sigma_m");
  v.requirePositive(max_range_m, "max_range_m");
  v.requireNonNegative(min_range_m, "min_range_m");
  v.check(!(min_range_m >= max_range_m), "min_range_m", "must be below max_range_m");
  v.check(std::isfinite(far_point_factor) && far_point_factor > 1.0, "far_point_factor",
          "must be a finite number > 1");
  // Far points are stored in the cloud's float: beyond FLT_MAX they became +inf, which the
  // integrator drops as non-finite instead of clearing space up to max range.
  if (std::isfinite(far_point_factor) && far_point_factor > 1.0) {
    v.check(!(max_range_m * far_point_factor > 1e30), "max_range_m",
            "times far_point_factor must be at most 1e30 m (a far point is a float)");
  }
  v.throwIfInvalid();
}

OpticalPose opticalPoseOf(const planning::RobotModel& robot, const RobotPose& base) {
  return toOptical(robot.sensorPose(base));
}

SimulatedDepthSensor::SimulatedDepthSensor(const SensorConfig& config)
    : config_(config), rng_(config.seed) {
  config_.validate();
  const double deg = internal::kDegToRad;
  const int w = config_.width_px, h = config_.height_px;
  fx_ = 0.5 * w / std::tan(0.5 * config_.horizontal_fov_deg * deg);
  fy_ = 0.5 * h / std::tan(0.5 * config_.vertical_fov_deg * deg);
  cx_ = 0.5 * (w - 1);
  cy_ = 0.5 * (h - 1);
  rays_C_.resize(static_cast<size_t>(w) * h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      rays_C_[static_cast<size_t>(v) * w + u] =
          Eigen::Vector3d((u - cx_) / fx_, (v - cy_) / fy_, 1.0).normalized();
    }
}

double sensedRange(const World& world, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                   double max_range_m) {
  // World::walkRay does not check (it runs ~1e9 times per mask): a zero direction read as "the
  // origin's cell up to max range", a non-unit one scaled every distance, a NaN range read as
  // "no hit". Cheap next to the walk.
  if (!(std::abs(dir.squaredNorm() - 1.0) <= 2e-6)) {
    std::ostringstream os;
    os << "sensedRange: dir (" << dir.transpose() << ") must be a finite unit vector";
    throw InvalidArgument(os.str());
  }
  if (!origin.allFinite()) throw InvalidArgument("sensedRange: origin is not finite");
  if (std::isnan(max_range_m)) throw InvalidArgument("sensedRange: max_range_m is NaN");
  const std::optional<RayHit> h =
      world.walkRay(origin, dir, max_range_m, [](int64_t, double, double) {});
  if (!h) return std::numeric_limits<double>::quiet_NaN();
  // A hair inside the hit cell: integrating the point then marks that cell (not the free cell in
  // front), even when the ray only clips a corner of it.
  const double r = h->t_enter_m + 0.5 * std::min(world.resolution(), h->t_exit_m - h->t_enter_m);
  return r < max_range_m ? r : std::numeric_limits<double>::quiet_NaN();
}

pcl::PointCloud<pcl::PointXYZ> SimulatedDepthSensor::capture(const World& world,
                                                             const OpticalPose& T_W_C,
                                                             std::mt19937_64& rng,
                                                             CaptureStats* stats) const {
  const size_t w = static_cast<size_t>(config_.width_px),
               h = static_cast<size_t>(config_.height_px);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  cloud.width = static_cast<uint32_t>(w);
  cloud.height = static_cast<uint32_t>(h);
  cloud.points.resize(w * h);
  const Pose& T = T_W_C.T_W_C();
  cloud.sensor_origin_ = Eigen::Vector4f(static_cast<float>(T.translation().x()),
                                         static_cast<float>(T.translation().y()),
                                         static_cast<float>(T.translation().z()), 0.0f);
  cloud.sensor_orientation_ = Eigen::Quaternionf(Eigen::Quaterniond(T.rotation()).cast<float>());
  const Eigen::Matrix3d R = T.linear();
  const Eigen::Vector3d origin = T.translation();
  const double sigma = config_.range_noise_sigma_m, max_r = config_.max_range_m;
  const double far = config_.far_point_factor * max_r;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::normal_distribution<double> noise(0.0, sigma > 0.0 ? sigma : 1.0);
  CaptureStats s;
  bool dense = true;
  for (size_t i = 0; i < w * h; ++i) {
    // Drawn for every pixel, in order: the generator's stream does not depend on the scene.
    const double n = sigma > 0.0 ? noise(rng) : 0.0;
    const Eigen::Vector3d& d_C = rays_C_[i];
    const double r = sensedRange(world, origin, R * d_C, max_r);
    pcl::PointXYZ& p = cloud.points[i];
    double m;
    if (std::isnan(r)) {
      ++s.no_return;
      if (!config_.no_return_as_far_point) {
        p.x = p.y = p.z = nan;
        dense = false;
        continue;
      }
      m = far;
    } else {
      m = r + n;
      if (m < config_.min_range_m) {
        ++s.too_near;
        p.x = p.y = p.z = nan;
        dense = false;
        continue;
      }
      ++s.hits;
    }
    p.x = static_cast<float>(d_C.x() * m);
    p.y = static_cast<float>(d_C.y() * m);
    p.z = static_cast<float>(d_C.z() * m);
  }
  cloud.is_dense = dense;
  if (stats) *stats = s;
  return cloud;
}

pcl::PointCloud<pcl::PointXYZ> SimulatedDepthSensor::capture(const World& world,
                                                             const OpticalPose& T_W_C,
                                                             CaptureStats* stats) {
  return capture(world, T_W_C, rng_, stats);
}

std::vector<double> SimulatedDepthSensor::trueRanges(const World& world,
                                                     const OpticalPose& T_W_C) const {
  std::vector<double> out(rays_C_.size());
  const Eigen::Matrix3d R = T_W_C.T_W_C().linear();
  const Eigen::Vector3d origin = T_W_C.T_W_C().translation();
  for (size_t i = 0; i < rays_C_.size(); ++i) {
    out[i] = sensedRange(world, origin, R * rays_C_[i], config_.max_range_m);
  }
  return out;
}

namespace {
std::string formatDouble(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

void writeFrame(const std::string& path, const pcl::PointCloud<pcl::PointXYZ>& cloud,
                const Eigen::Vector3d& t, const Eigen::Quaterniond& q) {
  const size_t n = cloud.points.size();
  if (n != static_cast<size_t>(cloud.width) * cloud.height || cloud.width == 0) {
    throw InvalidArgument(path + ": writeFramePcd: the cloud holds " + std::to_string(n) +
                          " points, not width x height = " + std::to_string(cloud.width) + " x " +
                          std::to_string(cloud.height));
  }
  if (!t.allFinite() || !q.coeffs().allFinite()) {
    throw InvalidArgument(path + ": writeFramePcd: the viewpoint is not finite");
  }
  std::string out;
  out += "# .PCD v0.7 - Point Cloud Data file format (csqmi simulated depth frame)\n";
  out += "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";
  out += "WIDTH " + std::to_string(cloud.width) + "\nHEIGHT " + std::to_string(cloud.height) + "\n";
  out += "VIEWPOINT " + formatDouble(t.x()) + " " + formatDouble(t.y()) + " " +
         formatDouble(t.z()) + " " + formatDouble(q.w()) + " " + formatDouble(q.x()) + " " +
         formatDouble(q.y()) + " " + formatDouble(q.z()) + "\n";
  out += "POINTS " + std::to_string(n) + "\nDATA binary\n";
  const size_t header = out.size();
  out.resize(header + n * 12);
  static_assert(sizeof(float) == 4, "PCD floats are 4 bytes");
  char* dst = &out[header];
  for (size_t i = 0; i < n; ++i) {
    // x86-64 and aarch64 are little-endian, as PCD binary data is.
    const float xyz[3] = {cloud.points[i].x, cloud.points[i].y, cloud.points[i].z};
    std::memcpy(dst + 12 * i, xyz, 12);
  }
  writeFileAtomically(path, [&](std::ostream& os) {
    os.write(out.data(), static_cast<std::streamsize>(out.size()));
  });
}
}  // namespace

void writeFramePcd(const std::string& path, const pcl::PointCloud<pcl::PointXYZ>& cloud,
                   const OpticalPose& T_W_C) {
  const Pose& T = T_W_C.T_W_C();
  writeFrame(path, cloud, T.translation(), Eigen::Quaterniond(T.rotation()));
}

void writeFramePcd(const std::string& path, const pcl::PointCloud<pcl::PointXYZ>& cloud) {
  writeFrame(path, cloud, cloud.sensor_origin_.head<3>().cast<double>(),
             cloud.sensor_orientation_.cast<double>());
}

}  // namespace csqmi::sim
