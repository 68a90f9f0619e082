// The PCD reader against PCL (the oracle): PCL's classic fixtures, the bundled real sequences,
// and clouds of many point types written by PCL itself in all three encodings. PCL also reads
// back what csqmi writes (PCD and PLY exports). This is the only io test file that includes PCL.
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "csqmi/core/error.hpp"
#include "csqmi/io/map_export.hpp"
#include "csqmi/io/pcd.hpp"
#include "csqmi/io/sequence.hpp"
#include "io_test_support.hpp"

using namespace csqmi;
using namespace csqmi::io;
using namespace csqmi::io::test;

namespace {

const std::string kData = CSQMI_DATA_DIR;

// Points bit-for-bit (NaN positions included), organized size and VIEWPOINT as PCL parsed it.
void requireCloudSameAsPcl(const std::string& path, const PcdCloud& mine) {
  INFO(path);
  pcl::PointCloud<pcl::PointXYZ> oracle;
  REQUIRE(pcl::io::loadPCDFile<pcl::PointXYZ>(path, oracle) == 0);
  REQUIRE(mine.points.size() == oracle.size());
  CHECK(mine.header.width == oracle.width);
  CHECK(mine.header.height == oracle.height);
  size_t mismatches = 0, nans = 0;
  for (size_t i = 0; i < oracle.size(); ++i) {
    const pcl::PointXYZ& o = oracle.points[i];
    const Eigen::Vector3f& m = mine.points[i];
    const bool same = floatBits(o.x) == floatBits(m.x()) && floatBits(o.y) == floatBits(m.y()) &&
                      floatBits(o.z) == floatBits(m.z());
    if (!same) ++mismatches;
    if (std::isnan(o.x)) ++nans;
  }
  CHECK(mismatches == 0);
  const auto& v = mine.header.viewpoint;
  for (int a = 0; a < 3; ++a) CHECK(static_cast<float>(v[a]) == oracle.sensor_origin_[a]);
  CHECK(static_cast<float>(v[3]) == oracle.sensor_orientation_.w());
  CHECK(static_cast<float>(v[4]) == oracle.sensor_orientation_.x());
  CHECK(static_cast<float>(v[5]) == oracle.sensor_orientation_.y());
  CHECK(static_cast<float>(v[6]) == oracle.sensor_orientation_.z());
  // And the pose built from it is PCL's orientation (normalised) and origin.
  const Eigen::Quaterniond q = oracle.sensor_orientation_.cast<double>().normalized();
  CHECK(mine.T_W_S.rotation().isApprox(q.toRotationMatrix(), 1e-6));
  CHECK((mine.T_W_S.translation() - oracle.sensor_origin_.head<3>().cast<double>()).norm() < 1e-6);
}

void requireSameAsPcl(const std::string& path) { requireCloudSameAsPcl(path, readPcd(path)); }

// A frame's points and pose against PCL's reading of its file.
void requireFrameSameAsPcl(const Frame& frame) {
  PcdCloud as_cloud;
  as_cloud.points = frame.S_points;
  as_cloud.header = readPcdHeader(frame.source);
  as_cloud.T_W_S = frame.T_W_S;
  CHECK(frame.width == as_cloud.header.width);
  CHECK(frame.height == as_cloud.header.height);
  requireCloudSameAsPcl(frame.source, as_cloud);
}

template <class PointT>
void fillRandom(pcl::PointCloud<PointT>* cloud, uint32_t width, uint32_t height,
                std::mt19937* rng) {
  std::uniform_real_distribution<float> u(-10.0f, 10.0f);
  cloud->width = width;
  cloud->height = height;
  cloud->is_dense = false;
  cloud->points.resize(static_cast<size_t>(width) * height);
  for (size_t i = 0; i < cloud->points.size(); ++i) {
    PointT& p = cloud->points[i];
    const bool invalid = height > 1 && i % 7 == 3;
    p.x = invalid ? std::numeric_limits<float>::quiet_NaN() : u(*rng);
    p.y = invalid ? std::numeric_limits<float>::quiet_NaN() : u(*rng);
    p.z = invalid ? std::numeric_limits<float>::quiet_NaN() : u(*rng);
  }
  cloud->sensor_origin_ = Eigen::Vector4f(u(*rng), u(*rng), u(*rng), 0.0f);
  cloud->sensor_orientation_ =
      Eigen::Quaternionf(Eigen::AngleAxisf(u(*rng), Eigen::Vector3f(1, 2, 3).normalized()));
}

// Saves `cloud` with PCL in all three encodings and compares both readers on each file.
template <class PointT>
void roundTripThroughPcl(const TempDir& dir, const std::string& name,
                         const pcl::PointCloud<PointT>& cloud) {
  pcl::PCDWriter w;
  const std::string ascii = dir.file(name + "_ascii.pcd");
  const std::string binary = dir.file(name + "_binary.pcd");
  const std::string compressed = dir.file(name + "_compressed.pcd");
  REQUIRE(w.writeASCII(ascii, cloud) == 0);
  REQUIRE(w.writeBinary(binary, cloud) == 0);
  REQUIRE(w.writeBinaryCompressed(compressed, cloud) == 0);
  requireSameAsPcl(ascii);
  requireSameAsPcl(binary);
  requireSameAsPcl(compressed);
}

}  // namespace

TEST_CASE("PCL fixtures read exactly as PCL reads them", "[pcd][pcl]") {
  for (const char* name : {"bunny.pcd", "bun0.pcd", "colored_cloud.pcd", "office1.pcd",
                           "cturtle.pcd", "milk_color.pcd", "car6.pcd", "octants.pcd"}) {
    requireSameAsPcl(kData + "/fixtures/pcl/" + name);
  }
  // The organized Kinect cloud really has NaNs, and they are kept in place.
  const PcdCloud office = readPcd(kData + "/fixtures/pcl/office1.pcd");
  CHECK(office.header.organized());
  size_t nans = 0;
  for (const auto& p : office.points) nans += std::isnan(p.x()) ? 1 : 0;
  CHECK(nans > 1000);
}

TEST_CASE("bundled real sequences read exactly as PCL reads them", "[pcd][pcl]") {
  for (const char* seq : {"slambook2_living_room", "sun3d_studyroom"}) {
    for (const std::string& f : listPcdFiles(kData + "/sequences/" + seq + "/pcd_stride2")) {
      requireSameAsPcl(f);
    }
  }
}

TEST_CASE("clouds of many point types written by PCL", "[pcd][pcl]") {
  TempDir dir;
  std::mt19937 rng(42);
  pcl::PointCloud<pcl::PointXYZ> xyz;
  fillRandom(&xyz, 50, 1, &rng);
  roundTripThroughPcl(dir, "xyz", xyz);
  pcl::PointCloud<pcl::PointXYZI> xyzi;  // PCL writes padding fields for this one
  fillRandom(&xyzi, 8, 6, &rng);
  for (auto& p : xyzi.points) p.intensity = 0.5f;
  roundTripThroughPcl(dir, "xyzi", xyzi);
  pcl::PointCloud<pcl::PointXYZRGBNormal> rgbn;
  fillRandom(&rgbn, 20, 10, &rng);
  for (auto& p : rgbn.points) {
    p.rgba = 0xFF336699u;
    p.normal_x = 1.0f;
    p.curvature = 0.1f;
  }
  roundTripThroughPcl(dir, "xyzrgbnormal", rgbn);
  pcl::PointCloud<pcl::PointXYZRGBA> rgba;
  fillRandom(&rgba, 33, 1, &rng);
  roundTripThroughPcl(dir, "xyzrgba", rgba);
  pcl::PointCloud<pcl::PointNormal> normals;
  fillRandom(&normals, 7, 3, &rng);
  roundTripThroughPcl(dir, "pointnormal", normals);
}

TEST_CASE("a count > 1 field before x, written by PCL as PCLPointCloud2", "[pcd][pcl]") {
  TempDir dir;
  pcl::PCLPointCloud2 c2;
  c2.width = 5;
  c2.height = 1;
  auto field = [](const std::string& name, uint32_t offset, uint32_t count) {
    pcl::PCLPointField f;
    f.name = name;
    f.offset = offset;
    f.datatype = pcl::PCLPointField::FLOAT32;
    f.count = count;
    return f;
  };
  c2.fields = {field("hist", 0, 3), field("x", 12, 1), field("y", 16, 1), field("z", 20, 1)};
  c2.point_step = 24;
  c2.row_step = c2.point_step * c2.width;
  c2.data.resize(c2.row_step);
  for (uint32_t i = 0; i < c2.width; ++i) {
    float rec[6] = {-1, -2, -3, 1.0f * i, 10.0f + i, 100.0f + i};
    std::memcpy(&c2.data[i * c2.point_step], rec, sizeof rec);
  }
  pcl::PCDWriter w;
  const std::string compressed = dir.file("hist_c.pcd");
  const std::string binary = dir.file("hist_b.pcd");
  const std::string ascii = dir.file("hist_a.pcd");
  REQUIRE(w.writeBinaryCompressed(compressed, c2) == 0);
  REQUIRE(w.writeBinary(binary, c2) == 0);
  REQUIRE(w.writeASCII(ascii, c2) == 0);
  for (const std::string& f : {compressed, binary, ascii}) {
    requireSameAsPcl(f);
    const PcdCloud c = readPcd(f);
    REQUIRE(c.points.size() == 5);
    CHECK(c.points[4] == Eigen::Vector3f(4, 14, 104));
  }
}

TEST_CASE("PCL reads what writePcd and exportOccupiedPcd write", "[pcd][pcl][write]") {
  TempDir dir;
  const std::string path = dir.file("w.pcd");
  const std::vector<Eigen::Vector3f> pts{{1, 2, 3}, {-0.5f, 1e-7f, 3e8f}};
  const Pose T_W_S = makePose(Eigen::Vector3d(0.1, -2, 3.5),
                              Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY())));
  writePcd(path, pts, {0.5f, 0.875f}, "probability", T_W_S);
  pcl::PCLPointCloud2 c2;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  REQUIRE(pcl::io::loadPCDFile(path, c2, origin, orientation) == 0);
  REQUIRE(c2.width * c2.height == 2);
  const auto it = std::find_if(c2.fields.begin(), c2.fields.end(),
                               [](const pcl::PCLPointField& f) { return f.name == "probability"; });
  REQUIRE(it != c2.fields.end());
  float p1;
  std::memcpy(&p1, &c2.data[c2.point_step + it->offset], 4);
  CHECK(p1 == 0.875f);
  pcl::PointCloud<pcl::PointXYZ> xyz;
  REQUIRE(pcl::io::loadPCDFile<pcl::PointXYZ>(path, xyz) == 0);
  CHECK(xyz.points[1].x == -0.5f);
  CHECK(xyz.points[1].y == 1e-7f);
  CHECK(xyz.points[1].z == 3e8f);
  CHECK((origin.head<3>().cast<double>() - T_W_S.translation()).norm() < 1e-6);
  CHECK(orientation.cast<double>().toRotationMatrix().isApprox(T_W_S.rotation(), 1e-6));

  // Occupied voxel centres of a small map: one occupied, one free, one occupied at a negative key.
  mapping::MapConfig config;
  config.resolution_m = 0.2;
  mapping::OccupancyMap map(config);
  map.setLogOdds({1, 2, 3}, 2.0f);
  map.setLogOdds({0, 0, 0}, -1.0f);
  map.setLogOdds({-4, 0, -1}, 0.5f);
  const std::string occ = dir.file("occ.pcd");
  exportOccupiedPcd(map, occ);
  REQUIRE(pcl::io::loadPCDFile(occ, c2) == 0);
  REQUIRE(c2.width * c2.height == 2);
  pcl::PointCloud<pcl::PointXYZ> centres;
  REQUIRE(pcl::io::loadPCDFile<pcl::PointXYZ>(occ, centres) == 0);
  // Key order (z, then y, then x): (-4, 0, -1) first.
  CHECK(centres.points[0].x == Approx(-0.7));
  CHECK(centres.points[0].y == Approx(0.1));
  CHECK(centres.points[0].z == Approx(-0.1));
  CHECK(centres.points[1].x == Approx(0.3));
  CHECK(centres.points[1].y == Approx(0.5));
  CHECK(centres.points[1].z == Approx(0.7));
  const auto pf = std::find_if(c2.fields.begin(), c2.fields.end(),
                               [](const pcl::PCLPointField& f) { return f.name == "probability"; });
  REQUIRE(pf != c2.fields.end());
  float prob[2];
  for (int i = 0; i < 2; ++i) std::memcpy(&prob[i], &c2.data[i * c2.point_step + pf->offset], 4);
  CHECK(prob[0] == Approx(1.0 / (1.0 + std::exp(-0.5))));
  CHECK(prob[1] == Approx(1.0 / (1.0 + std::exp(-2.0))));

  // The same cells as PLY, read by PCL's PLY reader.
  const std::string ply = dir.file("occ.ply");
  exportOccupiedPly(map, ply);
  pcl::PCLPointCloud2 p2;
  REQUIRE(pcl::io::loadPLYFile(ply, p2) == 0);
  REQUIRE(p2.width * p2.height == 2);
  pcl::PointCloud<pcl::PointXYZ> ply_xyz;
  pcl::fromPCLPointCloud2(p2, ply_xyz);
  CHECK(ply_xyz.points[0].x == Approx(-0.7));
  CHECK(ply_xyz.points[1].z == Approx(0.7));
  const auto plyf =
      std::find_if(p2.fields.begin(), p2.fields.end(),
                   [](const pcl::PCLPointField& f) { return f.name == "probability"; });
  REQUIRE(plyf != p2.fields.end());
  float ply_prob;
  std::memcpy(&ply_prob, &p2.data[p2.point_step + plyf->offset], 4);
  CHECK(ply_prob == Approx(1.0 / (1.0 + std::exp(-2.0))));
  CHECK(dir.entries().size() == 3);
}

TEST_CASE("one cloud and one buffer set read files of every encoding and size in turn",
          "[pcd][pcl][reuse]") {
  // Each read must equal PCL's reading of that file, whatever the cloud and buffers held before:
  // big then small then big again, packed x y z (read straight into the points), wider binary
  // records (read in 1 MiB chunks), ascii, compressed, and a header longer than the first read.
  TempDir dir;
  std::mt19937 rng(7);
  pcl::PCDWriter w;
  std::vector<std::string> files;
  pcl::PointCloud<pcl::PointXYZ> big;
  fillRandom(&big, 400, 250, &rng);  // organized, with NaNs; 1.2 MB of packed x y z
  files.push_back(dir.file("big_xyz_binary.pcd"));
  REQUIRE(w.writeBinary(files.back(), big) == 0);
  pcl::PointCloud<pcl::PointXYZ> small;
  fillRandom(&small, 3, 1, &rng);
  files.push_back(dir.file("small_xyz_ascii.pcd"));
  REQUIRE(w.writeASCII(files.back(), small) == 0);
  pcl::PointCloud<pcl::PointXYZRGBNormal> wide;  // 32-byte records: the chunked path, 2 chunks
  fillRandom(&wide, 200, 210, &rng);
  files.push_back(dir.file("wide_binary.pcd"));
  REQUIRE(w.writeBinary(files.back(), wide) == 0);
  pcl::PointCloud<pcl::PointXYZI> xyzi;
  fillRandom(&xyzi, 640, 48, &rng);
  files.push_back(dir.file("xyzi_compressed.pcd"));
  REQUIRE(w.writeBinaryCompressed(files.back(), xyzi) == 0);
  files.push_back(dir.file("small_xyz_binary.pcd"));
  REQUIRE(w.writeBinary(files.back(), small) == 0);
  // 70 KiB of comment lines before the header: more than the reader's first 64 KiB read.
  {
    const std::string plain = readFile(files.front());
    std::string longer;
    for (int i = 0; i < 2000; ++i) longer += "# a comment line that only makes the header long\n";
    files.push_back(dir.file("long_header.pcd"));
    writeFile(files.back(), longer + plain);
  }
  for (const char* seq : {"slambook2_living_room", "sun3d_studyroom"}) {
    for (const std::string& f : listPcdFiles(kData + "/sequences/" + seq + "/pcd_stride2")) {
      files.push_back(f);
    }
  }
  PcdCloud cloud;
  PcdReadBuffers buffers;
  for (int pass = 0; pass < 2; ++pass) {
    for (const std::string& f : files) {
      readPcdInto(f, &cloud, &buffers);
      requireCloudSameAsPcl(f, cloud);
    }
  }
  // Reading into a cloud without buffers gives the same.
  for (const std::string& f : {files[0], files[2], files[3]}) {
    readPcdInto(f, &cloud);
    requireCloudSameAsPcl(f, cloud);
  }
  // Errors still name the file, and the cloud and buffers stay usable afterwards.
  const std::string truncated = dir.file("truncated.pcd");
  const std::string bytes = readFile(files.front());
  writeFile(truncated, bytes.substr(0, bytes.size() - 100));
  CSQMI_REQUIRE_THROWS_NAMING(readPcdInto(truncated, &cloud, &buffers), ParseError, truncated,
                              "truncated data");
  readPcdInto(files[3], &cloud, &buffers);
  requireCloudSameAsPcl(files[3], cloud);
}

TEST_CASE("FramePrefetcher hands out the frames PCL reads, in order", "[sequence][pcl][reuse]") {
  for (const char* seq : {"slambook2_living_room", "sun3d_studyroom"}) {
    const auto source = openSequence({kData + "/sequences/" + seq + "/pcd_stride2"});
    const std::vector<std::string> files =
        listPcdFiles(kData + "/sequences/" + seq + "/pcd_stride2");
    for (size_t ahead : {size_t{0}, size_t{1}, size_t{3}}) {
      INFO(seq << ", " << ahead << " frame(s) ahead");
      FramePrefetcher frames(*source, ahead);
      size_t n = 0;
      while (const Frame* f = frames.next()) {
        REQUIRE(n < files.size());
        CHECK(f->index == n);
        CHECK(f->source == files[n]);
        requireFrameSameAsPcl(*f);
        ++n;
      }
      CHECK(n == files.size());
      CHECK(frames.next() == nullptr);
    }
  }
}
