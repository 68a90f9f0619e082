#pragma once
/// @file Header-only PCL adapter: integrate a pcl::PointCloud<PointT> for any PointT with x, y, z.
/// Uses the cloud's sensor_origin_ / sensor_orientation_ as T_W_S unless a pose is given.
#include <pcl/point_cloud.h>

#include "csqmi/mapping/scan_integrator.hpp"

namespace csqmi::mapping {

/// Sensor-to-world pose stored in a PCL cloud (its VIEWPOINT).
template <class PointT>
[[nodiscard]] Pose cloudViewpoint(const pcl::PointCloud<PointT>& cloud) {
  const Eigen::Vector4f& o = cloud.sensor_origin_;
  const Eigen::Quaternionf& q = cloud.sensor_orientation_;
  return makePose(o.head<3>().cast<double>(), q.cast<double>(), "cloud viewpoint");
}

/// Integrates `cloud` (points in the sensor frame) with sensor-to-world pose T_W_S.
template <class PointT>
ScanStats insertPointCloud(ScanIntegrator& integrator, const pcl::PointCloud<PointT>& cloud,
                           const Pose& T_W_S) {
  static_assert(sizeof(PointT) % sizeof(float) == 0, "PointT must be float-aligned");
  if (cloud.empty()) return integrator.integrate(nullptr, 0, 3, T_W_S);
  const float* first = &cloud.points.front().x;
  return integrator.integrate(first, cloud.size(), sizeof(PointT) / sizeof(float), T_W_S);
}

/// Integrates `cloud` using its own VIEWPOINT as T_W_S.
template <class PointT>
ScanStats insertPointCloud(ScanIntegrator& integrator, const pcl::PointCloud<PointT>& cloud) {
  return insertPointCloud(integrator, cloud, cloudViewpoint(cloud));
}

}  // namespace csqmi::mapping
