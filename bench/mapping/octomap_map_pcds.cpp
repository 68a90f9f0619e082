/// @file octomap_map_pcds: the OctoMap peer of the whole-process benchmark
/// (scripts/bench_map_process.sh). It maps a PCD sequence the way a PCL + OctoMap user would:
/// pcl::io::loadPCDFile into one pcl::PointCloud<pcl::PointXYZ>, finite points into an
/// octomap::Pointcloud, OcTree::insertPointCloud with the cloud's VIEWPOINT as the frame origin,
/// then writeBinary. Same parameters as `csqmi map`: 0.1 m, max range 4.5 m, OctoMap's default
/// sensor model (csqmi's defaults are the same), discretize on request.
///
///   octomap_map_pcds [--discretize] [--resolution M] [--max-range M] [--output F.bt]
///                    DIR_OR_PCD_FILES...
///
/// A directory is read in natural file-name order (2.pcd before 10.pcd), as `csqmi map` does.
#include <octomap/OcTree.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

namespace {

// Digit runs compare by value, everything else by byte.
bool naturalLess(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) &&
        std::isdigit(static_cast<unsigned char>(b[j]))) {
      size_t i1 = i, j1 = j;
      while (i1 < a.size() && std::isdigit(static_cast<unsigned char>(a[i1]))) ++i1;
      while (j1 < b.size() && std::isdigit(static_cast<unsigned char>(b[j1]))) ++j1;
      const unsigned long long va = std::strtoull(a.substr(i, i1 - i).c_str(), nullptr, 10);
      const unsigned long long vb = std::strtoull(b.substr(j, j1 - j).c_str(), nullptr, 10);
      if (va != vb) return va < vb;
      i = i1;
      j = j1;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

std::vector<std::string> inputFiles(const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  if (inputs.size() == 1 && fs::is_directory(inputs[0])) {
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(inputs[0])) {
      if (e.is_regular_file() && e.path().extension() == ".pcd") files.push_back(e.path().string());
    }
    std::sort(files.begin(), files.end(), [](const std::string& x, const std::string& y) {
      return naturalLess(fs::path(x).filename().string(), fs::path(y).filename().string());
    });
    return files;
  }
  return inputs;
}

}  // namespace

int main(int argc, char** argv) {
  double resolution = 0.1, max_range = 4.5;
  bool discretize = false;
  std::string output;
  std::vector<std::string> inputs;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--discretize") {
      discretize = true;
    } else if (a == "--resolution" && i + 1 < argc) {
      resolution = std::atof(argv[++i]);
    } else if (a == "--max-range" && i + 1 < argc) {
      max_range = std::atof(argv[++i]);
    } else if (a == "--output" && i + 1 < argc) {
      output = argv[++i];
    } else if (a == "--help") {
      std::printf(
          "usage: octomap_map_pcds [--discretize] [--resolution M] [--max-range M] "
          "[--output F.bt] DIR_OR_PCD_FILES...\n");
      return 0;
    } else {
      inputs.push_back(a);
    }
  }
  const std::vector<std::string> files = inputFiles(inputs);
  if (files.empty() || !(resolution > 0.0)) {
    std::fprintf(stderr, "octomap_map_pcds: no input files (or a bad --resolution)\n");
    return 2;
  }
  octomap::OcTree tree(resolution);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  octomap::Pointcloud scan;
  size_t points = 0;
  double insert_ms = 0.0;
  for (const std::string& f : files) {
    if (pcl::io::loadPCDFile<pcl::PointXYZ>(f, cloud) != 0) {
      std::fprintf(stderr, "octomap_map_pcds: cannot read %s\n", f.c_str());
      return 1;
    }
    scan.clear();
    scan.reserve(cloud.size());
    for (const pcl::PointXYZ& p : cloud.points) {
      if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))
        scan.push_back(p.x, p.y, p.z);
    }
    points += cloud.size();
    const Eigen::Quaternionf& q = cloud.sensor_orientation_;
    const octomap::pose6d frame(
        octomath::Vector3(cloud.sensor_origin_.x(), cloud.sensor_origin_.y(),
                          cloud.sensor_origin_.z()),
        octomath::Quaternion(q.w(), q.x(), q.y(), q.z()));
    const auto t0 = std::chrono::steady_clock::now();
    tree.insertPointCloud(scan, octomap::point3d(0, 0, 0), frame, max_range, false, discretize);
    insert_ms +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
  if (!output.empty() && !tree.writeBinary(output)) {
    std::fprintf(stderr, "octomap_map_pcds: cannot write %s\n", output.c_str());
    return 1;
  }
  std::printf(
      "octomap_map_pcds: %zu frames, %zu points, %zu leaf nodes, %.1f ms in insertPointCloud%s\n",
      files.size(), points, tree.getNumLeafNodes(), insert_ms, discretize ? " (discretize)" : "");
  return 0;
}
