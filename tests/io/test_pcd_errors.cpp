// Every malformed PCD must raise a csqmi error that names the file and the problem, and no
// input (including random corruption of real files) may crash the reader.
#include <catch2/catch.hpp>
#include <random>

#include "csqmi/core/error.hpp"
#include "csqmi/io/pcd.hpp"
#include "io_test_support.hpp"

using namespace csqmi;
using namespace csqmi::io;
using namespace csqmi::io::test;

namespace {

struct Header {
  std::string version = "VERSION 0.7\n";
  std::string fields = "FIELDS x y z\n";
  std::string size = "SIZE 4 4 4\n";
  std::string type = "TYPE F F F\n";
  std::string count = "COUNT 1 1 1\n";
  std::string width = "WIDTH 2\n";
  std::string height = "HEIGHT 1\n";
  std::string viewpoint = "VIEWPOINT 0 0 0 1 0 0 0\n";
  std::string points = "POINTS 2\n";
  std::string data = "DATA ascii\n";
  [[nodiscard]] std::string str() const {
    return version + fields + size + type + count + width + height + viewpoint + points + data;
  }
};

// Writes `content`, expects ParseError naming the file, the problem and (if > 0) the line.
void expectParseError(const TempDir& dir, const std::string& content, const std::string& problem,
                      int line = -1) {
  static int n = 0;
  const std::string path = dir.file("bad" + std::to_string(n++) + ".pcd");
  writeFile(path, content);
  INFO("problem: " << problem);
  CSQMI_REQUIRE_THROWS_NAMING((void)readPcd(path), ParseError, path, problem);
  try {
    (void)readPcd(path);
  } catch (const ParseError& e) {
    CHECK(e.file() == path);
    if (line >= 0) CHECK(e.line() == line);
  }
}

const std::string kTwoPoints = "1 2 3\n4 5 6\n";

}  // namespace

TEST_CASE("missing, unreadable or directory inputs are IoError", "[pcd][errors]") {
  TempDir dir;
  const std::string missing = dir.file("nope.pcd");
  CSQMI_REQUIRE_THROWS_NAMING((void)readPcd(missing), IoError, missing, "no such file");
  CSQMI_REQUIRE_THROWS_NAMING((void)readPcdHeader(missing), IoError, missing, "no such file");
  CSQMI_REQUIRE_THROWS_NAMING((void)readPcd(dir.path()), IoError, dir.path(), "is a directory");
}

TEST_CASE("garbled headers name the line and the problem", "[pcd][errors]") {
  TempDir dir;
  Header h;
  SECTION("empty file") { expectParseError(dir, "", "empty file"); }
  SECTION("truncated header without DATA") {
    const std::string full = h.str();
    expectParseError(dir, full.substr(0, full.find("POINTS")), "truncated header");
    expectParseError(dir, full.substr(0, full.size() - 4), "DATA is 'as'", 10);
  }
  SECTION("unknown keyword") {
    h.height = "HEIGTH 1\n";
    expectParseError(dir, h.str() + kTwoPoints, "unknown header keyword 'HEIGTH'", 7);
  }
  SECTION("keywords out of order") {
    std::swap(h.size, h.type);
    expectParseError(dir, h.str() + kTwoPoints, "SIZE must come before TYPE", 4);
  }
  SECTION("duplicate keyword") {
    h.width += "WIDTH 2\n";
    expectParseError(dir, h.str() + kTwoPoints, "duplicate WIDTH (first at line 6)", 7);
  }
  SECTION("SIZE arity differs from FIELDS") {
    h.size = "SIZE 4 4\n";
    expectParseError(dir, h.str() + kTwoPoints, "SIZE has 2 values but FIELDS has 3", 3);
  }
  SECTION("TYPE arity differs from FIELDS") {
    h.type = "TYPE F F F F\n";
    expectParseError(dir, h.str() + kTwoPoints, "TYPE has 4 values but FIELDS has 3", 4);
  }
  SECTION("COUNT arity differs from FIELDS") {
    h.count = "COUNT 1\n";
    expectParseError(dir, h.str() + kTwoPoints, "COUNT has 1 values but FIELDS has 3", 5);
  }
  SECTION("SIZE before FIELDS") {
    h.fields = "";
    expectParseError(dir, h.str() + kTwoPoints, "SIZE given before FIELDS", 2);
  }
  SECTION("bad SIZE, TYPE and COUNT values") {
    h.size = "SIZE 4 3 4\n";
    expectParseError(dir, h.str() + kTwoPoints, "SIZE of field 'y' is '3'", 3);
    h.size = "SIZE 4 4 4\n";
    h.type = "TYPE F Q F\n";
    expectParseError(dir, h.str() + kTwoPoints, "TYPE of field 'y' is 'Q'", 4);
    h.type = "TYPE F F F\n";
    h.count = "COUNT 1 0 1\n";
    expectParseError(dir, h.str() + kTwoPoints, "COUNT of field 'y' is '0'", 5);
  }
  SECTION("unsupported VERSION") {
    h.version = "VERSION 2.0\n";
    expectParseError(dir, h.str() + kTwoPoints, "unsupported VERSION '2.0'", 1);
  }
  SECTION("non-numeric and negative WIDTH") {
    h.width = "WIDTH two\n";
    expectParseError(dir, h.str() + kTwoPoints, "WIDTH expects one non-negative whole number", 6);
    h.width = "WIDTH -2\n";
    expectParseError(dir, h.str() + kTwoPoints, "WIDTH expects one non-negative whole number", 6);
  }
  SECTION("WIDTH * HEIGHT differs from POINTS") {
    h.height = "HEIGHT 2\n";
    expectParseError(dir, h.str() + kTwoPoints, "WIDTH * HEIGHT = 2 * 2 = 4 differs from POINTS 2",
                     9);
  }
  SECTION("missing x") {
    h.fields = "FIELDS a y z\n";
    expectParseError(dir, h.str() + kTwoPoints, "FIELDS has no 'x'", 2);
  }
  SECTION("missing POINTS") {
    h.points = "";
    expectParseError(dir, h.str() + kTwoPoints, "header has no POINTS line");
  }
  SECTION("x not float32") {
    h.size = "SIZE 8 4 4\n";
    expectParseError(dir, h.str() + kTwoPoints, "field 'x' must be one float32", 4);
    h.size = "SIZE 4 4 4\n";
    h.type = "TYPE F U F\n";
    expectParseError(dir, h.str() + kTwoPoints, "field 'y' must be one float32", 4);
    h.type = "TYPE F F F\n";
    h.count = "COUNT 1 1 2\n";
    expectParseError(dir, h.str() + kTwoPoints, "field 'z' must be one float32", 4);
  }
  SECTION("unknown DATA") {
    h.data = "DATA binary_lzma\n";
    expectParseError(dir, h.str(), "DATA is 'binary_lzma'", 10);
  }
  SECTION("VIEWPOINT problems") {
    h.viewpoint = "VIEWPOINT 0 0 0 0 0 0 0\n";
    expectParseError(dir, h.str() + kTwoPoints,
                     "quaternion (qw qx qy qz) = (0 0 0 0) has zero norm", 8);
    h.viewpoint = "VIEWPOINT nan 0 0 1 0 0 0\n";
    expectParseError(dir, h.str() + kTwoPoints, "has a non-finite value", 8);
    h.viewpoint = "VIEWPOINT 0 0 0 1 0 0\n";
    expectParseError(dir, h.str() + kTwoPoints, "VIEWPOINT expects 7 numbers", 8);
    h.viewpoint = "VIEWPOINT 0 0 0 1 0 zero 0\n";
    expectParseError(dir, h.str() + kTwoPoints, "VIEWPOINT value 6 'zero' is not a number", 8);
  }
  SECTION("binary junk instead of a header") {
    std::string junk = "\x89PNG\r\n";
    junk += std::string("\0\0\0\rIHDR", 8);
    expectParseError(dir, junk, "unknown header keyword");
    expectParseError(dir, std::string("VERSION 0.7\nFIELDS x\0y z\n", 25), "binary bytes", 2);
  }
  SECTION("a header line without end") {
    expectParseError(dir, std::string(3u << 20, 'A'), "no DATA line in the first");
  }
}

TEST_CASE("ascii data that disagrees with the header", "[pcd][errors]") {
  TempDir dir;
  Header h;
  SECTION("fewer points than declared") {
    expectParseError(dir, h.str() + "1 2 3\n", "file holds 1 points, the header declares 2");
  }
  SECTION("more points than declared") {
    expectParseError(dir, h.str() + kTwoPoints + "7 8 9\n", "more points than the 2", 13);
  }
  SECTION("a non-numeric token") {
    expectParseError(dir, h.str() + "1 2 3\n4 five 6\n",
                     "value 2 'five' of point 1 is not a number", 12);
    expectParseError(dir, h.str() + "1 2 3\n4 5.0.1 6\n", "'5.0.1'", 12);
  }
  SECTION("wrong number of values on a line") {
    expectParseError(dir, h.str() + "1 2 3\n4 5\n", "point 1 has 2 values, the header declares 3",
                     12);
  }
  SECTION("a coordinate that does not fit a float") {
    expectParseError(dir, h.str() + "1 2 3\n4 1e60 6\n", "does not fit a float32", 12);
  }
  SECTION("huge POINTS with little data does not allocate for it") {
    h.width = "WIDTH 4000000000\n";
    h.points = "POINTS 4000000000\n";
    expectParseError(dir, h.str() + kTwoPoints,
                     "file holds 2 points, the header declares 4000000000");
  }
  SECTION("huge COUNTs with little data do not allocate for them") {
    // 3 + 200 * 2^24 = 3,355,443,203 values per point (regression input of tests/fuzz/ pcd):
    // rejected against the 12 bytes of data before any per-value table is allocated.
    std::string names, sizes, types, counts;
    for (int i = 0; i < 200; ++i) {
      names += " f" + std::to_string(i);
      sizes += " 1";
      types += " U";
      counts += " 16777216";
    }
    h.fields = "FIELDS x y z" + names + "\n";
    h.size = "SIZE 4 4 4" + sizes + "\n";
    h.type = "TYPE F F F" + types + "\n";
    h.count = "COUNT 1 1 1" + counts + "\n";
    expectParseError(dir, h.str() + kTwoPoints,
                     "the header declares 3355443203 values per point (FIELDS / COUNT) but only "
                     "12 bytes of point data follow");
  }
}

TEST_CASE("binary data shorter than declared", "[pcd][errors]") {
  TempDir dir;
  Header h;
  h.data = "DATA binary\n";
  std::string data;
  for (int i = 0; i < 5; ++i) appendF32(&data, 1.0f);
  expectParseError(dir, h.str() + data,
                   "file holds 20 bytes of point data, header declares 2 points needing 24 bytes");
  h.width = "WIDTH 4294967295\n";
  h.height = "HEIGHT 4294967295\n";
  h.points = "POINTS 18446744065119617025\n";
  expectParseError(dir, h.str() + data, "overflows");
}

TEST_CASE("corrupted binary_compressed data", "[pcd][errors]") {
  TempDir dir;
  Header h;
  h.data = "DATA binary_compressed\n";
  std::string soa;
  for (int i = 0; i < 6; ++i) appendF32(&soa, static_cast<float>(i));
  const std::string good = compressedSection(soa);  // 8 + 25 bytes
  SECTION("fewer than 8 bytes after the header") {
    expectParseError(dir, h.str() + good.substr(0, 5), "needs at least 8");
  }
  SECTION("compressed size beyond the file (truncated)") {
    expectParseError(dir, h.str() + good.substr(0, good.size() - 3),
                     "compressed size 25 exceeds the 22 bytes that follow");
  }
  SECTION("uncompressed size differs from the header") {
    std::string bad = good;
    bad[4] = 23;
    expectParseError(dir, h.str() + bad, "uncompressed size 23 differs from the 24 bytes");
  }
  SECTION("impossible expansion is rejected before allocating") {
    h.width = "WIDTH 100000000\n";
    h.points = "POINTS 100000000\n";
    std::string bad;
    appendU32(&bad, 4);
    appendU32(&bad, 1200000000u);
    bad += std::string(4, '\0');
    expectParseError(dir, h.str() + bad, "cannot expand to 1200000000");
  }
  SECTION("LZF stream that fails to decode") {
    std::string bad = good;
    bad[0] = 20;  // declare a shorter stream: its 24-byte literal run then overruns it
    expectParseError(dir, h.str() + bad, "LZF decompression of 20 bytes to 24 failed");
    std::string backref = good;
    backref[8] = static_cast<char>(0xE0);  // a back reference at output position 0
    expectParseError(dir, h.str() + backref, "LZF decompression");
  }
}

TEST_CASE("random corruption of real files never crashes the reader", "[pcd][errors][fuzz]") {
  TempDir dir;
  const std::string fixtures = std::string(CSQMI_DATA_DIR) + "/fixtures/pcl/";
  std::mt19937 rng(20150526);
  size_t errors = 0, successes = 0;
  for (const char* name : {"car6.pcd", "octants.pcd", "colored_cloud.pcd", "bunny.pcd"}) {
    const std::string original = readFile(fixtures + name);
    REQUIRE(!original.empty());
    for (int trial = 0; trial < 150; ++trial) {
      std::string s = original;
      const int mode = trial % 3;
      if (mode == 0) {  // flip a few bytes anywhere
        for (int k = 0; k < 3; ++k) s[rng() % s.size()] ^= static_cast<char>(1 + rng() % 255);
      } else if (mode == 1) {  // truncate
        s.resize(rng() % s.size());
      } else {  // corrupt the first 400 bytes (header and compressed sizes)
        const size_t span = std::min<size_t>(400, s.size());
        s[rng() % span] = static_cast<char>(rng() % 256);
      }
      const std::string path = dir.file("fuzz.pcd");
      writeFile(path, s);
      try {
        const PcdCloud c = readPcd(path);
        CHECK(c.points.size() == c.header.points);
        ++successes;
      } catch (const csqmi::Error& e) {
        CHECK_THAT(e.what(), Catch::Contains(path));
        ++errors;
      }
    }
  }
  CHECK(errors > 100);
  INFO("successes " << successes);
}
