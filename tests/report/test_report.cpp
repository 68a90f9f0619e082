// csqmi::report without a browser. Oracle: an independent decoder written here (base64, zlib's
// uncompress, the bundle layout, the varint cell coding) must give back the run's own files byte
// for byte and the map history cell for cell; dumpCounts must equal MapHistory::countsAt; bad
// directories are errors that name the problem and leave no report behind.
#include <zlib.h>

#include <unistd.h>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <tuple>

#include "csqmi/core/error.hpp"
#include "csqmi/mapping/map_file.hpp"
#include "csqmi/report/report.hpp"
#include "csqmi/sim/map_history.hpp"

using namespace csqmi;
namespace fs = std::filesystem;
namespace mp = csqmi::mapping;
namespace sm = csqmi::sim;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}
void spit(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary);
  out << s;
}

std::vector<uint8_t> unbase64(const std::string& s) {
  auto val = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::vector<uint8_t> out;
  uint32_t acc = 0;
  int bits = 0;
  for (char c : s) {
    const int v = val(c);
    if (v < 0) continue;  // padding and white space
    acc = (acc << 6) | static_cast<uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<uint8_t>(acc >> bits));
    }
  }
  return out;
}

// name -> bytes, from the page's data element.
std::map<std::string, std::string> bundleOf(const std::string& html) {
  const std::string open = "<script id=\"csqmi-data\" type=\"application/octet-stream\">";
  const size_t a = html.find(open);
  REQUIRE(a != std::string::npos);
  const size_t b = html.find("</script>", a);
  const std::vector<uint8_t> z = unbase64(html.substr(a + open.size(), b - a - open.size()));
  std::vector<uint8_t> raw(64u << 20);
  uLongf n = raw.size();
  REQUIRE(uncompress(raw.data(), &n, z.data(), z.size()) == Z_OK);
  raw.resize(n);
  auto u32 = [&](size_t p) {
    uint32_t v;
    std::memcpy(&v, raw.data() + p, 4);
    return v;
  };
  REQUIRE(std::string(raw.begin(), raw.begin() + 4) == "CSQB");
  REQUIRE(u32(4) == 1);
  std::map<std::string, std::string> s;
  size_t p = 16;
  for (uint32_t i = 0, count = u32(8); i < count; ++i) {
    const uint32_t len = u32(p);
    const std::string name(raw.begin() + p + 4, raw.begin() + p + 4 + len);
    p = (p + 4 + len + 7) / 8 * 8;
    uint64_t bytes;
    std::memcpy(&bytes, raw.data() + p, 8);
    p += 8;
    CHECK(p % 8 == 0);
    s[name] = std::string(raw.begin() + p, raw.begin() + p + bytes);
    p = (p + bytes + 7) / 8 * 8;
  }
  CHECK(p == raw.size());
  return s;
}

uint64_t varint(const std::string& b, size_t* p) {
  uint64_t v = 0;
  int shift = 0;
  while (true) {
    const uint8_t c = static_cast<uint8_t>(b[(*p)++]);
    v |= static_cast<uint64_t>(c & 0x7f) << shift;
    if (!(c & 0x80)) return v;
    shift += 7;
  }
}

// CSV rows of strings (RFC 4180 quoting), header first.
std::vector<std::vector<std::string>> csvRows(const std::string& t) {
  std::vector<std::vector<std::string>> rows(1);
  std::string f;
  bool q = false;
  for (size_t i = 0; i < t.size(); ++i) {
    if (q && t[i] == '"' && i + 1 < t.size() && t[i + 1] == '"') {
      f += '"';
      ++i;
    } else if (t[i] == '"') {
      q = !q;
    } else if (!q && t[i] == ',') {
      rows.back().push_back(f);
      f.clear();
    } else if (!q && t[i] == '\n') {
      rows.back().push_back(f);
      f.clear();
      rows.emplace_back();
    } else {
      f += t[i];
    }
  }
  if (rows.back().empty()) rows.pop_back();
  return rows;
}
// The columnar form back to rows: "n 0x1E header 0x1E column 0x1E column ...", fields by 0x1F.
std::vector<std::vector<std::string>> fromColumns(const std::string& c) {
  auto split = [](const std::string& s, char sep) {
    std::vector<std::string> out(1);
    for (char ch : s) {
      if (ch == sep) {
        out.emplace_back();
      } else {
        out.back() += ch;
      }
    }
    return out;
  };
  const std::vector<std::string> parts = split(c, '\x1e');
  const size_t n = std::stoul(parts.at(0));
  std::vector<std::vector<std::string>> rows{split(parts.at(1), '\x1f')};
  for (size_t r = 0; r < n; ++r) {
    rows.emplace_back();
    for (size_t k = 2; k < parts.size(); ++k) rows.back().push_back(split(parts[k], '\x1f').at(r));
  }
  return rows;
}

// A run directory with a map history from random hits and misses over 30 frames.
sm::MapHistory makeRun(const fs::path& dir) {
  fs::create_directories(dir);
  mp::OccupancyMap map(mp::MapConfig{});
  sm::MapHistoryRecorder rec(map);
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int> c(-20, 19);
  for (int f = 0; f < 30; ++f) {
    for (int w = 0; w < 200; ++w) {
      const mp::VoxelKey k(c(rng), c(rng), c(rng) / 4);
      if (rng() % 3 == 0) {
        (void)map.integrateHit(k);
      } else {
        (void)map.integrateMiss(k);
      }
    }
    rec.record(map, 0.5 * f);
  }
  sm::writeMapHistory(rec.history(), (dir / "map_history.bin").string());
  spit(dir / "metrics.csv",
       "time_s,entropy_bits,known_fraction,distance_m\n0,100,0,0\n14.5,50,0.5,3\n");
  spit(dir / "steps.csv",
       "step,time_s,status,future_field,reason\n0,1,planned,42,\"cluster 3, 1 s\"\n");
  spit(dir / "summary.json", "{\"stop_reason\": \"max_time\", \"end_time_s\": 14.5}\n");
  return rec.history();
}

}  // namespace

TEST_CASE("a report embeds the run's files and its map history, decodable as documented",
          "[report]") {
  const fs::path dir =
      fs::temp_directory_path() / ("csqmi_test_report_" + std::to_string(getpid()));
  fs::remove_all(dir);
  const sm::MapHistory h = makeRun(dir);
  REQUIRE(h.flip_cell.size() > 10);
  const report::ReportInfo info = report::writeReport(dir.string());
  CHECK(info.kind == report::RunKind::kExplore);
  CHECK(info.has_history);
  CHECK(info.out_path == (dir / "report.html").string());
  const std::string html = slurp(dir / "report.html");
  CHECK(info.bytes == html.size());
  // Self-contained: no script, style or link loaded from anywhere; three comes as data: URLs.
  CHECK(html.find("src=") == std::string::npos);
  CHECK(html.find("<link") == std::string::npos);
  CHECK(html.find("\"three\":\"data:text/javascript;base64,") != std::string::npos);
  CHECK(html.find("{{") == std::string::npos);  // every template token filled

  const std::map<std::string, std::string> s = bundleOf(html);
  REQUIRE(s.count("summary.json") == 1);
  CHECK(s.at("summary.json") == slurp(dir / "summary.json"));
  // CSV files as columns: the same fields as the file's rows (quoted commas included).
  for (const char* f : {"metrics.csv", "steps.csv"}) {
    REQUIRE(s.count(std::string(f) + ".cols") == 1);
    CHECK(fromColumns(s.at(std::string(f) + ".cols")) == csvRows(slurp(dir / f)));
  }
  CHECK(csvRows(slurp(dir / "steps.csv")).at(1).at(4) == "cluster 3, 1 s");
  const nlohmann::json meta = nlohmann::json::parse(s.at("meta.json"));
  CHECK(meta["kind"] == "explore");
  CHECK(meta["replay"] == true);
  const auto& cm = meta["cells"];
  REQUIRE(cm["count"].get<size_t>() == h.keys.size());
  const int64_t lx = cm["lo"][0], ly = cm["lo"][1], lz = cm["lo"][2];
  const int64_t nx = cm["dims"][0], ny = cm["dims"][1];
  // Decode the cells: (key -> known time, first state, flip times) must equal the history's.
  using Cell = std::tuple<double, int, std::vector<double>>;
  std::map<std::tuple<int, int, int>, Cell> want, got;
  for (size_t i = 0; i < h.keys.size(); ++i)
    want[{h.keys[i].x, h.keys[i].y, h.keys[i].z}] = {
        h.times_s[h.known_at[i]], h.first_occupied[i], {}};
  for (size_t f = 0; f < h.flip_cell.size(); ++f) {
    const mp::VoxelKey& k = h.keys[h.flip_cell[f]];
    std::get<2>(want[{k.x, k.y, k.z}]).push_back(h.times_s[h.flip_at[f]]);
  }
  const std::string& times_b = s.at("times");
  std::vector<double> times(times_b.size() / 8);
  std::memcpy(times.data(), times_b.data(), times_b.size());
  CHECK(times == h.times_s);
  const std::string &gap = s.at("cells.gap"), &kn = s.at("cells.known"),
                    &first = s.at("cells.first");
  std::vector<std::tuple<int, int, int>> keys;
  size_t gp = 0, kp = 0;
  int64_t L = 0, known = 0;
  for (size_t i = 0; i < h.keys.size(); ++i) {
    const uint64_t g = varint(gap, &gp);
    L = i == 0 ? static_cast<int64_t>(g) : L + static_cast<int64_t>(g);
    if (i > 0) CHECK(g >= 1);  // strictly ascending
    const uint64_t z = varint(kn, &kp);
    known += (z & 1) ? -static_cast<int64_t>((z + 1) / 2) : static_cast<int64_t>(z / 2);
    const std::tuple<int, int, int> k{static_cast<int>(lx + L % nx),
                                      static_cast<int>(ly + (L / nx) % ny),
                                      static_cast<int>(lz + L / nx / ny)};
    keys.push_back(k);
    got[k] = {times.at(static_cast<size_t>(known)), first.at(i), {}};
  }
  CHECK(gp == gap.size());
  CHECK(kp == kn.size());
  const std::string &nfl = s.at("cells.flips"), &fdt = s.at("flips.dt");
  size_t np = 0, dp = 0;
  for (size_t i = 0; i < keys.size(); ++i) {
    const uint64_t count = varint(nfl, &np);
    double prev_index = -1;
    // Each cell's flips: differences of time indices, the first from the cell's known time.
    size_t t = 0;
    for (size_t k = 0; k < times.size(); ++k)
      if (times[k] == std::get<0>(got[keys[i]])) t = k;
    for (uint64_t k = 0; k < count; ++k) {
      t += varint(fdt, &dp);
      CHECK(static_cast<double>(t) > prev_index);
      prev_index = static_cast<double>(t);
      std::get<2>(got[keys[i]]).push_back(times.at(t));
    }
  }
  CHECK(np == nfl.size());
  CHECK(dp == fdt.size());
  CHECK(got == want);

  // The counts oracle.
  const std::vector<report::MapCounts> rows = report::dumpCounts(dir.string());
  REQUIRE(rows.size() == h.times_s.size());
  for (const report::MapCounts& r : rows) {
    const sm::MapHistory::Counts c = h.countsAt(r.t_s);
    CHECK(r.known == c.known);
    CHECK(r.occupied == c.occupied);
    const report::MapCounts at = report::dumpCounts(dir.string(), r.t_s).at(0);
    CHECK(at.occupied == r.occupied);
  }
  CHECK(report::dumpCounts(dir.string(), -1.0).at(0).known == 0);

  // --no-free: only the cells that are ever occupied.
  report::ReportOptions o;
  o.free_cells = false;
  const report::ReportInfo small =
      report::writeReport(dir.string(), (dir / "small.html").string(), o);
  std::vector<uint8_t> ever(h.first_occupied);
  for (uint32_t c : h.flip_cell) ever[c] = 1;
  CHECK(small.cells == static_cast<size_t>(std::count(ever.begin(), ever.end(), 1)));
  fs::remove_all(dir);
}

TEST_CASE("bad run directories are errors naming the problem, with no report written", "[report]") {
  const fs::path dir =
      fs::temp_directory_path() / ("csqmi_test_report_bad_" + std::to_string(getpid()));
  fs::remove_all(dir);
  CHECK_THROWS_WITH(report::writeReport(dir.string()), Catch::Contains("not a directory"));
  fs::create_directories(dir);
  CHECK_THROWS_WITH(report::writeReport(dir.string()),
                    Catch::Contains("not a csqmi run directory"));
  makeRun(dir);
  const std::string hist = slurp(dir / "map_history.bin");
  spit(dir / "map_history.bin", hist.substr(0, hist.size() / 2));
  CHECK_THROWS_AS(report::writeReport(dir.string()), ParseError);
  CHECK_THROWS_WITH(report::writeReport(dir.string()), Catch::Contains("map_history.bin"));
  CHECK_FALSE(fs::exists(dir / "report.html"));
  // An older run: no history, a final map: the report still comes, without replay.
  fs::remove(dir / "map_history.bin");
  mp::OccupancyMap final_map(mp::MapConfig{});
  (void)final_map.integrateHit(mp::VoxelKey(1, 2, 3));
  (void)final_map.integrateMiss(mp::VoxelKey(1, 2, 4));
  mp::saveMap(final_map, (dir / "map.csqmi").string());
  const report::ReportInfo info = report::writeReport(dir.string());
  CHECK_FALSE(info.has_history);
  CHECK(info.cells == 2);
  CHECK(report::dumpCounts(dir.string(), 0.0).at(0).occupied == 1);
  CHECK(report::dumpCounts(dir.string(), 1e9).at(0).known == 2);
  spit(dir / "summary.json", "{\"stop_reason\": ");
  CHECK_THROWS_WITH(report::writeReport(dir.string()),
                    Catch::Contains("summary.json") && Catch::Contains("not valid JSON"));
  fs::remove_all(dir);
}
