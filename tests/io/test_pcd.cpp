// PCD reader on hand-written files whose values are known by construction.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "csqmi/core/error.hpp"
#include "csqmi/io/pcd.hpp"
#include "io_test_support.hpp"

using namespace csqmi;
using namespace csqmi::io;
using namespace csqmi::io::test;

namespace {
const float kNaN = std::numeric_limits<float>::quiet_NaN();

std::string header(const std::string& fields, const std::string& size, const std::string& type,
                   const std::string& count, int width, int height, const std::string& data,
                   const std::string& viewpoint = "0 0 0 1 0 0 0") {
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " +
         size + "\nTYPE " + type + "\nCOUNT " + count + "\nWIDTH " + std::to_string(width) +
         "\nHEIGHT " + std::to_string(height) + "\nVIEWPOINT " + viewpoint + "\nPOINTS " +
         std::to_string(width * height) + "\nDATA " + data + "\n";
}

void requireSameBits(const Eigen::Vector3f& got, float x, float y, float z) {
  CHECK(floatBits(got.x()) == floatBits(x));
  CHECK(floatBits(got.y()) == floatBits(y));
  CHECK(floatBits(got.z()) == floatBits(z));
}
}  // namespace

TEST_CASE("lzfDecompress decodes literal runs and back references", "[pcd][lzf]") {
  // "abc" as a literal run (control 2), then a long back reference: control 0xE0 (length code 7,
  // distance high bits 0), extra length byte 0 (length 7 + 0 + 2 = 9), distance low byte 2 (3).
  const uint8_t in[] = {0x02, 'a', 'b', 'c', 0xE0, 0x00, 0x02, 0x20, 0x00};
  // The final short reference: control 0x20 (length 1 + 2 = 3), distance 0 + 1 = 1: a run of 'c'.
  uint8_t out[15];
  REQUIRE(lzfDecompress(in, sizeof in, out, sizeof out));
  CHECK(std::string(reinterpret_cast<char*>(out), sizeof out) == "abcabcabcabcccc");

  SECTION("wrong output size is rejected") {
    uint8_t big[16];
    CHECK_FALSE(lzfDecompress(in, sizeof in, big, sizeof big));
    uint8_t small[14];
    CHECK_FALSE(lzfDecompress(in, sizeof in, small, sizeof small));
  }
  SECTION("a reference before the start of the output is rejected") {
    const uint8_t bad[] = {0x00, 'a', 0x20, 0x05};  // distance 6 with 1 byte of output
    uint8_t o[4];
    CHECK_FALSE(lzfDecompress(bad, sizeof bad, o, sizeof o));
  }
  SECTION("a literal run longer than the input is rejected") {
    const uint8_t bad[] = {0x1F, 'a', 'b'};
    uint8_t o[32];
    CHECK_FALSE(lzfDecompress(bad, sizeof bad, o, sizeof o));
  }
  SECTION("a back reference cut after its control byte is rejected") {
    const uint8_t bad[] = {0x00, 'a', 0xE0};
    uint8_t o[12];
    CHECK_FALSE(lzfDecompress(bad, sizeof bad, o, sizeof o));
  }
  SECTION("empty input gives empty output") { CHECK(lzfDecompress(nullptr, 0, nullptr, 0)); }
}

TEST_CASE("ascii PCD with known values, comments, blank lines and CRLF", "[pcd]") {
  TempDir dir;
  const std::string path = dir.file("a.pcd");
  writeFile(path,
            "# a comment\r\n\r\nVERSION 0.7\r\nFIELDS x y z\r\nSIZE 4 4 4\r\nTYPE F F F\r\n"
            "COUNT 1 1 1\r\nWIDTH 3\r\nHEIGHT 1\r\nVIEWPOINT 1 2 3 0.70710678 0 0 0.70710678\r\n"
            "POINTS 3\r\nDATA ascii\r\n1.5 -2e-3 +7\r\n\r\nnan NaN 0.1\r\n  4\t5   6  \r\n");
  const PcdCloud c = readPcd(path);
  REQUIRE(c.points.size() == 3);
  requireSameBits(c.points[0], 1.5f, -2e-3f, 7.0f);
  CHECK(std::isnan(c.points[1].x()));
  CHECK(std::isnan(c.points[1].y()));
  CHECK(floatBits(c.points[1].z()) == floatBits(0.1f));
  requireSameBits(c.points[2], 4.0f, 5.0f, 6.0f);
  CHECK(c.header.width == 3);
  CHECK(c.header.height == 1);
  CHECK(c.header.data == PcdDataFormat::kAscii);
  CHECK(c.header.has_viewpoint);
  // 90 degrees about z, then translated by (1, 2, 3).
  const Eigen::Vector3d p = c.T_W_S * Eigen::Vector3d(1, 0, 0);
  CHECK(p.x() == Approx(1.0).margin(1e-7));
  CHECK(p.y() == Approx(3.0).margin(1e-7));
  CHECK(p.z() == Approx(3.0).margin(1e-7));
}

TEST_CASE("v0.5 PCD without HEIGHT and VIEWPOINT", "[pcd]") {
  TempDir dir;
  const std::string path = dir.file("old.pcd");
  writeFile(path,
            "VERSION .5\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nPOINTS 2\n"
            "DATA ascii\n1 2 3\n4 5 6\n");
  const PcdCloud c = readPcd(path);
  REQUIRE(c.points.size() == 2);
  requireSameBits(c.points[1], 4, 5, 6);
  CHECK(c.header.height == 1);
  CHECK_FALSE(c.header.has_viewpoint);
  CHECK(c.T_W_S.isApprox(Pose::Identity()));
}

TEST_CASE("binary organized PCD keeps NaN points in place", "[pcd]") {
  TempDir dir;
  const std::string path = dir.file("org.pcd");
  std::string s = header("x y z", "4 4 4", "F F F", "1 1 1", 2, 2, "binary");
  const float v[4][3] = {{1, 2, 3}, {kNaN, kNaN, kNaN}, {-1, -2, -3}, {0.25f, kNaN, 8}};
  for (const auto& p : v) {
    for (float f : p) appendF32(&s, f);
  }
  writeFile(path, s);
  const PcdCloud c = readPcd(path);
  REQUIRE(c.points.size() == 4);
  CHECK(c.header.organized());
  CHECK(c.header.width == 2);
  CHECK(c.header.height == 2);
  requireSameBits(c.points[0], 1, 2, 3);
  CHECK(c.points[1].array().isNaN().all());
  requireSameBits(c.points[2], -1, -2, -3);
  CHECK(c.points[3].x() == 0.25f);
  CHECK(std::isnan(c.points[3].y()));
  CHECK(c.points[3].z() == 8.0f);
}

TEST_CASE("binary XYZI with a padding field and a count > 1 field before x", "[pcd]") {
  TempDir dir;
  const std::string path = dir.file("xyzi.pcd");
  // Record: hist (3 x u16 = 6 bytes), x y z (float), _ (4 x u8 padding), intensity (float).
  std::string s =
      header("hist x y z _ intensity", "2 4 4 4 1 4", "U F F F U F", "3 1 1 1 4 1", 2, 1, "binary");
  for (int i = 0; i < 2; ++i) {
    for (int k = 0; k < 3; ++k) s += std::string("\x01\x02", 2);
    appendF32(&s, 10.0f * i + 1);
    appendF32(&s, 10.0f * i + 2);
    appendF32(&s, 10.0f * i + 3);
    s += std::string("\xAA\xBB\xCC\xDD", 4);
    appendF32(&s, 99.0f);
  }
  writeFile(path, s);
  const PcdHeader h = readPcdHeader(path);
  REQUIRE(h.fields.size() == 6);
  CHECK(h.fields[1].offset == 6);
  CHECK(h.fields[4].offset == 18);
  CHECK(h.fields[5].offset == 22);
  CHECK(h.point_bytes == 26);
  const PcdCloud c = readPcd(path);
  REQUIRE(c.points.size() == 2);
  requireSameBits(c.points[0], 1, 2, 3);
  requireSameBits(c.points[1], 11, 12, 13);
}

TEST_CASE("ascii with count > 1 and padding fields", "[pcd]") {
  TempDir dir;
  const std::string path = dir.file("cnt.pcd");
  writeFile(path, header("n x _ y z", "4 4 4 4 4", "F F F F F", "2 1 1 1 1", 2, 1, "ascii") +
                      "7 8 1 padding 2 3\n9 10 4 x 5 6\n");
  const PcdCloud c = readPcd(path);
  REQUIRE(c.points.size() == 2);
  requireSameBits(c.points[0], 1, 2, 3);
  requireSameBits(c.points[1], 4, 5, 6);
}

TEST_CASE("binary_compressed is decoded as structure of arrays", "[pcd]") {
  TempDir dir;
  const std::string path = dir.file("c.pcd");
  // Fields rgb (u32), x, y, z, n (2 floats); 3 points. SoA: rgb[3], x[3], y[3], z[3], n[6].
  std::string soa;
  for (int i = 0; i < 3; ++i) appendU32(&soa, 0xFF00FF00u + i);
  for (int a = 0; a < 3; ++a) {
    for (int i = 0; i < 3; ++i) appendF32(&soa, (a == 1 && i == 1) ? kNaN : 100.0f * a + i);
  }
  for (int i = 0; i < 6; ++i) appendF32(&soa, -1.0f);
  std::string s = header("rgb x y z n", "4 4 4 4 4", "U F F F F", "1 1 1 1 2", 3, 1,
                         "binary_compressed", "0.5 -1 2 0 1 0 0");
  s += compressedSection(soa);
  s += std::string(100, '\0');  // PCL pads its files; trailing bytes are ignored
  writeFile(path, s);
  const PcdCloud c = readPcd(path);
  REQUIRE(c.points.size() == 3);
  requireSameBits(c.points[0], 0, 100, 200);
  CHECK(c.points[1].x() == 1.0f);
  CHECK(std::isnan(c.points[1].y()));
  CHECK(c.points[1].z() == 201.0f);
  requireSameBits(c.points[2], 2, 102, 202);
  // qw = 0, qx = 1: 180 degrees about x.
  const Eigen::Vector3d p = c.T_W_S * Eigen::Vector3d(0, 1, 1);
  CHECK(p.x() == Approx(0.5));
  CHECK(p.y() == Approx(-2.0));
  CHECK(p.z() == Approx(1.0));
}

TEST_CASE("empty clouds in every encoding", "[pcd]") {
  TempDir dir;
  for (const char* data : {"ascii", "binary", "binary_compressed"}) {
    const std::string path = dir.file(std::string("e_") + data + ".pcd");
    std::string s = header("x y z", "4 4 4", "F F F", "1 1 1", 0, 1, data);
    if (std::string(data) == "binary_compressed") s += std::string(8, '\0');
    writeFile(path, s);
    CHECK(readPcd(path).points.empty());
  }
}

TEST_CASE("writePcd writes the documented header and little-endian floats", "[pcd][write]") {
  TempDir dir;
  const std::string path = dir.file("w.pcd");
  writePcd(path, {Eigen::Vector3f(1, 2, 3), Eigen::Vector3f(-4, 5.5f, kNaN)}, {0.25f, 0.75f},
           "probability");
  const std::string bytes = readFile(path);
  const std::string expected_header =
      "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z probability\n"
      "SIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
      "POINTS 2\nDATA binary\n";
  REQUIRE(bytes.substr(0, expected_header.size()) == expected_header);
  std::string data;
  for (float f : {1.0f, 2.0f, 3.0f, 0.25f, -4.0f, 5.5f, kNaN, 0.75f}) appendF32(&data, f);
  CHECK(bytes.substr(expected_header.size()) == data);
  CHECK(dir.entries().size() == 1);  // no temporary left behind
}

TEST_CASE("writePcd rejects bad arguments and leaves no file", "[pcd][write]") {
  TempDir dir;
  const std::string path = dir.file("bad.pcd");
  const std::vector<Eigen::Vector3f> pts{Eigen::Vector3f(1, 2, 3)};
  CSQMI_REQUIRE_THROWS_NAMING(writePcd(path, pts, {1.0f, 2.0f}, "p"), InvalidArgument, path,
                              "2 p values for 1 points");
  CSQMI_REQUIRE_THROWS_NAMING(writePcd(path, pts, {1.0f}, ""), InvalidArgument, path,
                              "no extra_name");
  CSQMI_REQUIRE_THROWS_NAMING(writePcd(path, pts, {1.0f}, "two words"), InvalidArgument, path,
                              "extra_name");
  CSQMI_REQUIRE_THROWS_NAMING(writePcd(path, pts, {1.0f}, "x"), InvalidArgument, path,
                              "other than x, y, z");
  Pose nan_pose = Pose::Identity();
  nan_pose.translation().x() = std::nan("");
  CSQMI_REQUIRE_THROWS_NAMING(writePcd(path, pts, {}, "", nan_pose), InvalidArgument, path,
                              "viewpoint is not finite");
  const std::string missing_dir = dir.file("no/such/dir/out.pcd");
  CSQMI_REQUIRE_THROWS_NAMING(writePcd(missing_dir, pts), IoError, missing_dir, "cannot open");
  CHECK(dir.entries().empty());
}
