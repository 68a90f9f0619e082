#include <dirent.h>
#include <unistd.h>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "csqmi/core/atomic_file.hpp"
#include "csqmi/core/error.hpp"

namespace {
std::string makeTempDir() {
  char tmpl[] = "/tmp/csqmi_core_XXXXXX";
  const char* d = mkdtemp(tmpl);
  REQUIRE(d != nullptr);
  return d;
}
std::vector<std::string> listDir(const std::string& dir) {
  std::vector<std::string> out;
  DIR* d = opendir(dir.c_str());
  while (dirent* e = readdir(d)) {
    std::string n = e->d_name;
    if (n != "." && n != "..") out.push_back(n);
  }
  closedir(d);
  return out;
}
std::string slurp(const std::string& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

TEST_CASE("writeFileAtomically writes the whole content and leaves no temporary") {
  const std::string dir = makeTempDir();
  const std::string path = dir + "/out.txt";
  csqmi::writeFileAtomically(path, [](std::ostream& o) { o << "hello"; });
  CHECK(slurp(path) == "hello");
  CHECK(listDir(dir) == std::vector<std::string>{"out.txt"});
}

TEST_CASE("a failing writer leaves the previous file intact and no temporary behind") {
  const std::string dir = makeTempDir();
  const std::string path = dir + "/out.txt";
  csqmi::writeFileAtomically(path, [](std::ostream& o) { o << "old"; });
  CHECK_THROWS_AS(csqmi::writeFileAtomically(path,
                                             [](std::ostream& o) {
                                               o << "half";
                                               throw csqmi::Error("boom");
                                             }),
                  csqmi::Error);
  CHECK(slurp(path) == "old");
  CHECK(listDir(dir).size() == 1);
}

TEST_CASE("writing into a missing directory is an IoError naming the path") {
  CHECK_THROWS_WITH(
      csqmi::writeFileAtomically("/nonexistent_dir_csqmi/x.bin", [](std::ostream& o) { o << 1; }),
      Catch::Contains("/nonexistent_dir_csqmi/x.bin"));
}

namespace {
// A hand-made byte pattern (every byte value, then a counter) the writer and the check build
// independently: a short, reordered or truncated file differs.
std::string patternBytes(size_t n) {
  std::string s(n, '\0');
  for (size_t i = 0; i < n; ++i) s[i] = static_cast<char>((i * 131u + (i >> 8)) & 0xFF);
  return s;
}
std::string slurpBinary(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

TEST_CASE("a large binary file arrives complete, byte for byte, and replaces the old one") {
  const std::string dir = makeTempDir();
  const std::string path = dir + "/big.bin";
  csqmi::writeFileAtomically(path, [](std::ostream& o) { o << "old"; });
  // 3 MiB + 7 bytes: more than any stream buffer, not a multiple of a page.
  const size_t n = (size_t{3} << 20) + 7;
  csqmi::writeFileAtomically(path, [&](std::ostream& o) {
    const std::string bytes = patternBytes(n);
    // In pieces, as the map writers do.
    for (size_t at = 0; at < n; at += 65536)
      o.write(bytes.data() + at, std::min<size_t>(65536, n - at));
  });
  const std::string got = slurpBinary(path);
  CHECK(got.size() == n);
  CHECK(got == patternBytes(n));
  CHECK(listDir(dir) == std::vector<std::string>{"big.bin"});
}

TEST_CASE("while the writer runs the final name still holds the old file, the temporary the new") {
  const std::string dir = makeTempDir();
  const std::string path = dir + "/out.txt";
  csqmi::writeFileAtomically(path, [](std::ostream& o) { o << "old"; });
  std::string seen_final;
  std::vector<std::string> seen_dir;
  csqmi::writeFileAtomicallyVia(path, [&](const std::string& tmp) {
    {
      std::ofstream f(tmp, std::ios::binary);
      f << "new content";
    }
    seen_final = slurp(path);
    seen_dir = listDir(dir);
    // The documented name: <final>.tmp.<pid>.<random>, in the same directory.
    CHECK(tmp.rfind(path + ".tmp.", 0) == 0);
    CHECK(csqmi::isAtomicTemporaryName(tmp));
  });
  CHECK(seen_final == "old");
  CHECK(seen_dir.size() == 2);
  CHECK(slurp(path) == "new content");
  CHECK(listDir(dir) == std::vector<std::string>{"out.txt"});
}

TEST_CASE("a writer by name that creates no file is an IoError and the old file stays") {
  const std::string dir = makeTempDir();
  const std::string path = dir + "/out.txt";
  csqmi::writeFileAtomically(path, [](std::ostream& o) { o << "old"; });
  CHECK_THROWS_AS(csqmi::writeFileAtomicallyVia(path, [](const std::string&) {}), csqmi::IoError);
  CHECK_THROWS_WITH(csqmi::writeFileAtomicallyVia(path, [](const std::string&) {}),
                    Catch::Contains(path) && Catch::Contains("did not create"));
  CHECK(slurp(path) == "old");
  CHECK(listDir(dir) == std::vector<std::string>{"out.txt"});
}

TEST_CASE("a bare file name is written in the working directory") {
  const std::string dir = makeTempDir();
  char* const old_cwd = getcwd(nullptr, 0);
  REQUIRE(old_cwd != nullptr);
  REQUIRE(chdir(dir.c_str()) == 0);
  // The directory fsync then opens "." (there is no slash in the name).
  CHECK_NOTHROW(csqmi::writeFileAtomically("bare.txt", [](std::ostream& o) { o << "x"; }));
  REQUIRE(chdir(old_cwd) == 0);
  std::free(old_cwd);
  CHECK(slurp(dir + "/bare.txt") == "x");
  CHECK(listDir(dir) == std::vector<std::string>{"bare.txt"});
}

TEST_CASE("temporary names are recognised, final names are not") {
  using csqmi::isAtomicTemporaryName;
  CHECK(isAtomicTemporaryName("map.csqmi.tmp.1234.56789"));
  CHECK(isAtomicTemporaryName("/a/b/metrics.csv.tmp.1.0"));
  CHECK_FALSE(isAtomicTemporaryName("map.csqmi"));
  CHECK_FALSE(isAtomicTemporaryName("map.tmp"));
  CHECK_FALSE(isAtomicTemporaryName("map.csqmi.tmp.1234"));
  CHECK_FALSE(isAtomicTemporaryName("map.csqmi.tmp.12a.5"));
  CHECK_FALSE(isAtomicTemporaryName(".tmp.1.2"));
  CHECK_FALSE(isAtomicTemporaryName("/a/.tmp.1.2"));
  CHECK_FALSE(isAtomicTemporaryName("x.tmp.1."));
}
