/// @file make_synthetic_pcds: writes the synthetic room sequence (tests/support/synthetic_room.hpp,
/// the mapping benchmark's scene) as organized 640x480 binary PCD files, one per scan, with
/// the sensor pose as VIEWPOINT. Input of the whole-process benchmark
/// (scripts/bench_map_process.sh), read by `csqmi map` and by the OctoMap program alike.
///
///   make_synthetic_pcds OUT_DIR [--scans N]     (default 20 scans: scan_00.pcd ... scan_19.pcd)
///
/// The writer is this file's own (FIELDS x y z, float32, DATA binary, WIDTH 640 HEIGHT 480,
/// VIEWPOINT at 17 significant digits), so the files depend on neither reader under test.
#include <Eigen/Geometry>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

#include "synthetic_room.hpp"

namespace {

bool writeScan(const std::string& path, const csqmi::test::SyntheticScan& scan, int width,
               int height) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return false;
  const Eigen::Quaterniond q(scan.T_W_S.rotation());
  const Eigen::Vector3d t = scan.T_W_S.translation();
  const int digits = std::numeric_limits<double>::max_digits10;
  std::fprintf(f,
               "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\n"
               "SIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH %d\nHEIGHT %d\n"
               "VIEWPOINT %.*g %.*g %.*g %.*g %.*g %.*g %.*g\nPOINTS %d\nDATA binary\n",
               width, height, digits, t.x(), digits, t.y(), digits, t.z(), digits, q.w(), digits,
               q.x(), digits, q.y(), digits, q.z(), width * height);
  // Eigen::Vector3f is three packed floats; x86-64 is little-endian, as PCD binary data is.
  static_assert(sizeof(Eigen::Vector3f) == 12, "packed xyz");
  const size_t n = scan.S_points.size();
  const bool ok = std::fwrite(scan.S_points.data(), 12, n, f) == n;
  return std::fclose(f) == 0 && ok;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0) {
    std::fprintf(stderr, "usage: make_synthetic_pcds OUT_DIR [--scans N]\n");
    return argc < 2 ? 2 : 0;
  }
  const std::string dir = argv[1];
  int scans = 20;
  for (int i = 2; i < argc; ++i) {
    if (std::strcmp(argv[i], "--scans") == 0 && i + 1 < argc) {
      scans = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr, "make_synthetic_pcds: unknown argument %s\n", argv[i]);
      return 2;
    }
  }
  if (scans < 1 || scans > 1000) {
    std::fprintf(stderr, "make_synthetic_pcds: --scans must be 1..1000\n");
    return 2;
  }
  constexpr int kWidth = 640, kHeight = 480;
  for (int k = 0; k < scans; ++k) {
    const csqmi::test::SyntheticScan scan =
        csqmi::test::syntheticRoomScan(k, Eigen::Vector3d::Zero(), kWidth, kHeight);
    char name[32];
    std::snprintf(name, sizeof name, "/scan_%02d.pcd", k);
    if (!writeScan(dir + name, scan, kWidth, kHeight)) {
      std::fprintf(stderr, "make_synthetic_pcds: cannot write %s%s\n", dir.c_str(), name);
      return 1;
    }
  }
  std::printf("make_synthetic_pcds: wrote %d scans (%dx%d, binary) to %s\n", scans, kWidth, kHeight,
              dir.c_str());
  return 0;
}
