#include <dirent.h>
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
