#include <pcl/point_types.h>
#include <catch2/catch.hpp>

#include "csqmi/mapping/pcl_adapter.hpp"

using namespace csqmi::mapping;

TEST_CASE("PCL adapter integrates any point type with x, y, z using the cloud's viewpoint") {
  pcl::PointCloud<pcl::PointXYZRGBNormal> cloud;
  pcl::PointXYZRGBNormal p;
  p.x = 1.0f;
  p.y = 0.0f;
  p.z = 0.0f;
  cloud.push_back(p);
  p.x = 0.0f;
  p.y = 0.0f;
  p.z = 0.55f;
  cloud.push_back(p);
  // Viewpoint: at (0.05, 0.05, 0.05), rotated 90 deg about z: sensor x -> world y.
  cloud.sensor_origin_ = Eigen::Vector4f(0.05f, 0.05f, 0.05f, 0.0f);
  cloud.sensor_orientation_ =
      Eigen::Quaternionf(Eigen::AngleAxisf(M_PI / 2, Eigen::Vector3f::UnitZ()));
  OccupancyMap map;
  ScanIntegrator integ(map, IntegratorConfig{});
  const ScanStats st = insertPointCloud(integ, cloud);
  CHECK(st.points_used == 2);
  CHECK(map.state(VoxelKey(0, 10, 0)) == CellState::kOccupied);  // (0.05, 1.05, 0.05)
  CHECK(map.state(VoxelKey(0, 5, 0)) == CellState::kFree);
  CHECK(map.state(VoxelKey(0, 0, 6)) == CellState::kOccupied);  // (0.05, 0.05, 0.6)
  pcl::PointCloud<pcl::PointXYZ> bad;
  bad.sensor_orientation_ = Eigen::Quaternionf(0, 0, 0, 0);
  bad.push_back(pcl::PointXYZ(1, 1, 1));
  CHECK_THROWS_WITH(insertPointCloud(integ, bad), Catch::Contains("zero norm"));
}
