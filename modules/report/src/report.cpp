#include "csqmi/report/report.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <sstream>
#include <string_view>
#include <utility>

#include "bundle.hpp"
#include "csqmi/core/atomic_file.hpp"
#include "csqmi/core/error.hpp"
#include "csqmi/io/map_export.hpp"
#include "csqmi/mapping/map_file.hpp"
#include "csqmi/sim/map_history.hpp"
#include "csqmi/sim/world.hpp"

namespace csqmi::report {

namespace detail {
const std::vector<std::pair<std::string_view, std::string_view>>& embeddedAssets();
}  // namespace detail

namespace {

namespace fs = std::filesystem;
using detail::Bundle;
using nlohmann::json;

std::string_view asset(std::string_view name) {
  for (const auto& [n, text] : detail::embeddedAssets())
    if (n == name) return text;
  throw Error(std::string("report: the embedded asset ") + std::string(name) + " is missing");
}

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw IoError(p.string() + ": cannot open");
  std::ostringstream os;
  os << in.rdbuf();
  if (in.bad()) throw IoError(p.string() + ": read error");
  return os.str();
}

json readJson(const fs::path& p) {
  try {
    return json::parse(readText(p));
  } catch (const json::exception& e) {
    throw ParseError(p.string(), 0, std::string("not valid JSON (") + e.what() + ")");
  }
}

bool has(const fs::path& dir, const char* name) { return fs::is_regular_file(dir / name); }

// Finds a file a run named by the path it was given on the command line: as is (absolute, or
// relative to the current directory), then relative to the run directory and its parents.
std::string locate(const std::string& given, const fs::path& run_dir) {
  if (given.empty()) return "";
  const fs::path g(given);
  if (fs::is_regular_file(g)) return g.string();
  if (g.is_relative()) {
    for (fs::path d = fs::absolute(run_dir); !d.empty(); d = d.parent_path()) {
      if (fs::is_regular_file(d / g)) return (d / g).string();
      if (d == d.parent_path()) break;
    }
  }
  if (fs::is_regular_file(run_dir / g.filename())) return (run_dir / g.filename()).string();
  return "";
}

// The final map of a run as a history with a single recording time: every known cell known at
// `t_s`, never flipped (what an older run directory, or a plan's input map, can show).
sim::MapHistory staticHistory(const mapping::OccupancyMap& map, double t_s) {
  sim::MapHistory h;
  h.resolution_m = map.resolution();
  if (map.numKnown() == 0) return h;
  h.times_s.push_back(t_s);
  map.forEachKnown([&](const mapping::VoxelKey& k, float v) {
    h.keys.push_back(k);
    h.known_at.push_back(0);
    h.first_occupied.push_back(map.stateOfLogOdds(v) == mapping::CellState::kOccupied ? 1 : 0);
  });
  return h;
}

mapping::OccupancyMap loadAnyMap(const std::string& path) {
  const fs::path p(path);
  const std::string ext = p.extension().string();
  if (ext == ".bt" || ext == ".ot") return io::importBt(path);
  return mapping::loadMap(path);
}

// Encodes the cells for web/report.js (sections "times", "cells.*", "flips.dt"): cells sorted
// by their linear index in the key box (x fastest), stored as varint gaps between consecutive
// indices, varint zigzag differences of consecutive known times, and one byte per cell for the
// first state; then each cell's flips (see below). Neighbouring
// cells mostly follow each other and become known together, so the varints are mostly one byte of
// 1 or 0, which deflate shrinks further.
void encodeCells(const sim::MapHistory& h, bool free_cells, Bundle* b, json* meta) {
  std::vector<uint8_t> ever(h.keys.size(), 0);
  for (size_t i = 0; i < h.keys.size(); ++i) ever[i] = h.first_occupied[i];
  for (uint32_t c : h.flip_cell) ever[c] = 1;
  std::vector<uint32_t> order;
  order.reserve(h.keys.size());
  for (size_t i = 0; i < h.keys.size(); ++i)
    if (free_cells || ever[i]) order.push_back(static_cast<uint32_t>(i));
  mapping::VoxelKey lo(0, 0, 0), hi(0, 0, 0);
  if (!order.empty()) {
    lo = hi = h.keys[order[0]];
    for (uint32_t i : order)
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], h.keys[i][a]);
        hi[a] = std::max(hi[a], h.keys[i][a]);
      }
  }
  const uint64_t nx = static_cast<uint64_t>(hi.x - lo.x) + 1;
  const uint64_t ny = static_cast<uint64_t>(hi.y - lo.y) + 1;
  const uint64_t nz = static_cast<uint64_t>(hi.z - lo.z) + 1;
  auto linear = [&](uint32_t i) {
    const mapping::VoxelKey& k = h.keys[i];
    return static_cast<uint64_t>(k.x - lo.x) +
           nx * (static_cast<uint64_t>(k.y - lo.y) + ny * static_cast<uint64_t>(k.z - lo.z));
  };
  std::sort(order.begin(), order.end(),
            [&](uint32_t a, uint32_t b) { return linear(a) < linear(b); });
  std::vector<uint32_t> rank(h.keys.size(), UINT32_MAX);
  for (size_t r = 0; r < order.size(); ++r) rank[order[r]] = static_cast<uint32_t>(r);
  std::vector<uint8_t> gaps, known, first;
  gaps.reserve(order.size() + 16);
  known.reserve(order.size() + 16);
  first.reserve(order.size());
  uint64_t prev_linear = 0;
  int64_t prev_known = 0;
  for (size_t r = 0; r < order.size(); ++r) {
    const uint32_t i = order[r];
    const uint64_t L = linear(i);
    detail::putVarint(&gaps, r == 0 ? L : L - prev_linear);
    prev_linear = L;
    detail::putVarint(&known, detail::zigzag(static_cast<int64_t>(h.known_at[i]) - prev_known));
    prev_known = h.known_at[i];
    first.push_back(h.first_occupied[i]);
  }
  // Flips grouped by cell (in the cells' order): a varint count per cell, then each cell's flip
  // times as varint differences, the first from the cell's known time.
  std::vector<std::vector<uint32_t>> by_cell(order.size());
  size_t n_flips = 0;
  for (size_t f = 0; f < h.flip_cell.size(); ++f) {
    if (rank[h.flip_cell[f]] == UINT32_MAX) continue;
    by_cell[rank[h.flip_cell[f]]].push_back(h.flip_at[f]);  // time order within a cell
    ++n_flips;
  }
  std::vector<uint8_t> flip_count, flip_dt;
  flip_count.reserve(order.size());
  for (size_t r = 0; r < order.size(); ++r) {
    detail::putVarint(&flip_count, by_cell[r].size());
    uint32_t prev = h.known_at[order[r]];
    for (uint32_t t : by_cell[r]) {
      detail::putVarint(&flip_dt, t - prev);
      prev = t;
    }
  }
  b->addArray("times", h.times_s);
  b->addArray("cells.gap", gaps);
  b->addArray("cells.known", known);
  b->addArray("cells.first", first);
  b->addArray("cells.flips", flip_count);
  b->addArray("flips.dt", flip_dt);
  (*meta)["cells"] = {{"count", order.size()},     {"lo", {lo.x, lo.y, lo.z}},
                      {"dims", {nx, ny, nz}},      {"resolution_m", h.resolution_m},
                      {"times", h.times_s.size()}, {"flips", n_flips},
                      {"free_cells", free_cells}};
}

// The ground truth's outline at height z_m: the boundary between free cells and the rest
// (occupied or unknown, which are walls to the simulated robot) in the world's slice at that
// height, as line segments (x0, y0, x1, y1), collinear unit edges merged.
std::vector<float> outlineSegments(const sim::World& w, double z_m) {
  std::vector<float> seg;
  const double res = w.resolution();
  const mapping::VoxelKey lo = w.minKey(), hi = w.maxKey();
  const int32_t kz = std::clamp(static_cast<int32_t>(std::floor(z_m / res)), lo.z, hi.z);
  auto open = [&](int32_t x, int32_t y) {
    return w.truth(mapping::VoxelKey(x, y, kz)) == sim::Truth::kFree;
  };
  // Edges on the line x = const (between columns x-1 and x), merged along y; then y = const.
  for (int pass = 0; pass < 2; ++pass) {
    const int32_t a0 = pass == 0 ? lo.x : lo.y, a1 = pass == 0 ? hi.x + 1 : hi.y + 1;
    const int32_t b0 = pass == 0 ? lo.y : lo.x, b1 = pass == 0 ? hi.y : hi.x;
    for (int32_t a = a0; a <= a1; ++a) {
      int32_t run_start = 0;
      bool in_run = false;
      for (int32_t bb = b0; bb <= b1 + 1; ++bb) {
        bool edge = false;
        if (bb <= b1) {
          const bool p = pass == 0 ? open(a - 1, bb) : open(bb, a - 1);
          const bool q = pass == 0 ? open(a, bb) : open(bb, a);
          edge = p != q;
        }
        if (edge && !in_run) {
          in_run = true;
          run_start = bb;
        } else if (!edge && in_run) {
          in_run = false;
          const float fa = static_cast<float>(a * res);
          const float s0 = static_cast<float>(run_start * res), s1 = static_cast<float>(bb * res);
          if (pass == 0) {
            seg.insert(seg.end(), {fa, s0, fa, s1});
          } else {
            seg.insert(seg.end(), {s0, fa, s1, fa});
          }
        }
      }
    }
  }
  return seg;
}

std::string htmlEscape(std::string_view s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

// Replaces every {{NAME}} of the template in one pass (values are never scanned for tokens); each
// name must occur at least once (a template edit that drops one is an error here, not a blank
// page), and the template may hold no other token.
std::string fillTemplate(std::string_view tpl,
                         const std::vector<std::pair<std::string, std::string>>& values) {
  std::string out;
  std::vector<bool> used(values.size(), false);
  size_t pos = 0;
  while (true) {
    const size_t at = tpl.find("{{", pos);
    if (at == std::string_view::npos) break;
    const size_t end = tpl.find("}}", at);
    if (end == std::string_view::npos) break;
    const std::string_view name = tpl.substr(at + 2, end - at - 2);
    size_t k = 0;
    while (k < values.size() && values[k].first != name) ++k;
    if (k == values.size())
      throw Error("report: the page template has an unknown {{" + std::string(name) + "}}");
    out.append(tpl.substr(pos, at - pos));
    out += values[k].second;
    used[k] = true;
    pos = end + 2;
  }
  out.append(tpl.substr(pos));
  for (size_t k = 0; k < values.size(); ++k)
    if (!used[k]) throw Error("report: the page template has no {{" + values[k].first + "}}");
  return out;
}

// Text that goes inside a <script> element must not close it.
void checkScriptSafe(std::string_view what, std::string_view text) {
  for (size_t i = text.find('<'); i != std::string_view::npos; i = text.find('<', i + 1)) {
    std::string w(text.substr(i, 8));
    std::transform(w.begin(), w.end(), w.begin(), [](unsigned char c) { return std::tolower(c); });
    if (w == "</script")
      throw Error(std::string("report: ") + std::string(what) + " contains </script");
  }
}

std::string dataUrl(std::string_view js) {
  return "data:text/javascript;base64," + detail::base64(js);
}

// The import map: three's module (its import of ./three.core.js rewritten to a bare name, since
// a relative import cannot resolve against a data: URL), three's core, OrbitControls (imports the
// bare name "three").
std::string importMap() {
  std::string module(asset("three.module.js"));
  size_t replaced = 0;
  for (const char* rel : {"'./three.core.js'", "'./three.core.min.js'", "\"./three.core.js\"",
                          "\"./three.core.min.js\""}) {
    const std::string r(rel);
    const char q = r[0];
    for (size_t at = module.find(r); at != std::string::npos; at = module.find(r, at + 1)) {
      module.replace(at, r.size(), std::string(1, q) + "three-core" + q);
      ++replaced;
    }
  }
  if (replaced == 0) {
    throw Error("report: three.module.js does not import ./three.core.js (three's layout changed)");
  }
  json m;
  m["imports"] = {{"three", dataUrl(module)},
                  {"three-core", dataUrl(asset("three.core.js"))},
                  {"three/addons/controls/OrbitControls.js", dataUrl(asset("OrbitControls.js"))}};
  return m.dump();
}

std::string threeVersion() {
  try {
    return json::parse(asset("three.package.json")).value("version", "");
  } catch (const json::exception&) {
    return "";
  }
}

void writeHtml(const std::string& path, const std::string& html) {
  writeFileAtomically(path, [&](std::ostream& os) {
    os.write(html.data(), static_cast<std::streamsize>(html.size()));
  });
}

std::string pageFor(std::string_view tpl, std::string_view app, const std::string& title,
                    const Bundle& b, bool with_three, size_t* data_bytes) {
  const std::vector<uint8_t> z = b.compressed();
  std::string data = detail::base64(z.data(), z.size());
  *data_bytes = data.size();
  const std::string script = std::string(asset("common.js")) + "\n" + std::string(app);
  checkScriptSafe("the page script", script);
  std::vector<std::pair<std::string, std::string>> v{{"TITLE", htmlEscape(title)},
                                                     {"CSS", std::string(asset("report.css"))}};
  if (with_three) v.emplace_back("IMPORTMAP", importMap());
  v.emplace_back("DATA", std::move(data));
  v.emplace_back("APP", script);
  return fillTemplate(tpl, v);
}

// RFC 4180 CSV (quoted fields, "" escapes, line breaks inside quotes) as columns of strings; rows
// shorter than the header are padded with empty fields. False for a row longer than the header
// or a field holding the separators of the columnar form.
bool csvColumns(std::string_view text, std::vector<std::vector<std::string>>* cols, size_t* rows) {
  std::vector<std::vector<std::string>> table;
  std::vector<std::string> row;
  std::string field;
  bool quoted = false, any = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\x1e' || c == '\x1f') return false;
    if (quoted) {
      if (c == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        field += c;
      }
      continue;
    }
    if (c == '"') {
      quoted = any = true;
    } else if (c == ',') {
      row.push_back(std::move(field));
      field.clear();
      any = true;
    } else if (c == '\n' || c == '\r') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      row.push_back(std::move(field));
      field.clear();
      table.push_back(std::move(row));
      row.clear();
      any = false;
    } else {
      field += c;
      any = true;
    }
  }
  if (any || !row.empty()) {
    row.push_back(std::move(field));
    table.push_back(std::move(row));
  }
  if (table.empty()) return false;
  const size_t n_cols = table[0].size();
  cols->assign(n_cols, {});
  for (size_t c = 0; c < n_cols; ++c) (*cols)[c].push_back(table[0][c]);
  for (size_t r = 1; r < table.size(); ++r) {
    if (table[r].size() > n_cols) return false;
    for (size_t c = 0; c < n_cols; ++c)
      (*cols)[c].push_back(c < table[r].size() ? table[r][c] : std::string());
  }
  *rows = table.size() - 1;
  return true;
}

// A CSV file goes in as columns (section "<name>.cols": the row count, then the header, then
// every column, separated by 0x1E; the fields of each by 0x1F): similar values sit together, and
// deflate packs a run's step_candidates.csv about 2.5 times smaller than row by row. A file that is
// not plain CSV goes in as it is.
void addIfPresent(Bundle* b, const fs::path& dir, const char* name, json* files) {
  if (!has(dir, name)) return;
  const std::string text = readText(dir / name);
  std::vector<std::vector<std::string>> cols;
  size_t rows = 0;
  const std::string n(name);
  if (n.size() > 4 && n.compare(n.size() - 4, 4, ".csv") == 0 && csvColumns(text, &cols, &rows)) {
    std::string out = std::to_string(rows);
    out += '\x1e';
    for (size_t c = 0; c < cols.size(); ++c) {
      if (c > 0) out += '\x1f';
      out += cols[c][0];
    }
    for (const std::vector<std::string>& col : cols) {
      out += '\x1e';
      for (size_t r = 1; r < col.size(); ++r) {
        if (r > 1) out += '\x1f';
        out += col[r];
      }
    }
    b->addText(n + ".cols", out);
  } else {
    b->addText(name, text);
  }
  files->push_back(name);
}

// The map of a run directory: the history when there is one, else the final map.
sim::MapHistory runMap(const fs::path& dir, RunKind kind, const json& summary, bool* replay,
                       std::vector<std::string>* notes) {
  *replay = false;
  if (kind == RunKind::kExplore && has(dir, "map_history.bin")) {
    *replay = true;
    return sim::readMapHistory((dir / "map_history.bin").string());
  }
  if (kind == RunKind::kExplore) {
    notes->push_back("no map_history.bin (a run from before it was written): final map only");
    if (has(dir, "map.csqmi")) {
      const double t = summary.value("end_time_s", 0.0);
      return staticHistory(mapping::loadMap((dir / "map.csqmi").string()), t);
    }
    notes->push_back("no map.csqmi either: no map");
    return {};
  }
  // A plan: the map it was given.
  std::string given;
  if (summary.contains("map") && summary["map"].is_object()) {
    given = summary["map"].value("path_absolute", "");
    if (given.empty() || !fs::is_regular_file(given)) given = summary["map"].value("file", "");
  }
  const std::string path = locate(given, dir);
  if (path.empty()) {
    notes->push_back("the plan's map (" + given + ") was not found: no map");
    return {};
  }
  return staticHistory(loadAnyMap(path), 0.0);
}

ReportInfo writeRunReport(const fs::path& dir, const std::string& out, RunKind kind,
                          const ReportOptions& opt) {
  ReportInfo info;
  info.kind = kind;
  info.out_path = out;
  const json summary = has(dir, "summary.json") ? readJson(dir / "summary.json") : json::object();
  Bundle b;
  json meta;
  meta["kind"] = toString(kind);
  meta["name"] = fs::absolute(dir).lexically_normal().filename().string();
  meta["three"] = threeVersion();
  json files = json::array();
  for (const char* f :
       {"summary.json", "metrics.csv", "steps.csv", "path.csv", "step_candidates.csv",
        "topdown_map.json", "candidates.csv", "clusters.csv", "sensing.csv"}) {
    addIfPresent(&b, dir, f, &files);
  }
  meta["files"] = files;
  bool replay = false;
  const sim::MapHistory h = runMap(dir, kind, summary, &replay, &info.notes);
  info.has_history = replay;
  meta["replay"] = replay;
  encodeCells(h, opt.free_cells, &b, &meta);
  info.cells = meta["cells"]["count"].get<size_t>();
  // The ground-truth outline at the robot's height band (explore runs with a world).
  std::string world = opt.world_path;
  if (world.empty() && summary.contains("world") && summary["world"].is_object()) {
    const std::string abs = summary["world"].value("path_absolute", "");
    world = fs::is_regular_file(abs) ? abs : locate(summary["world"].value("file", ""), dir);
  }
  if (!world.empty()) {
    double z = 0.5;
    if (has(dir, "topdown_map.json")) {
      const json band = readJson(dir / "topdown_map.json");
      if (band.contains("z_band_m") && band["z_band_m"].size() == 2)
        z = 0.5 * (band["z_band_m"][0].get<double>() + band["z_band_m"][1].get<double>());
    }
    const double res =
        summary.contains("world") ? summary["world"].value("resolution_m", 0.1) : 0.1;
    // A world given with --world must load; the run's own is optional (the file may have
    // changed or moved since): without it the report has no outline and says why.
    std::optional<sim::World> w;
    if (!opt.world_path.empty()) {
      w = sim::World::load(world, res);
    } else {
      try {
        w = sim::World::load(world, res);
      } catch (const Error& e) {
        info.notes.push_back(std::string("the run's world could not be loaded: no outline (") +
                             e.what() + ")");
      }
    }
    if (w) {
      const std::vector<float> seg = outlineSegments(*w, z);
      b.addArray("outline", seg);
      meta["outline"] = {{"file", world}, {"z_m", z}, {"segments", seg.size() / 4}};
    }
  } else if (kind == RunKind::kExplore) {
    info.notes.push_back("no ground-truth world found: no outline");
  }
  meta["notes"] = info.notes;
  b.addText("meta.json", meta.dump());
  const std::string title =
      std::string("csqmi ") + toString(kind) + ": " + meta["name"].get<std::string>();
  const std::string html =
      pageFor(asset("report.html"), asset("report.js"), title, b, true, &info.data_bytes);
  writeHtml(out, html);
  info.bytes = html.size();
  return info;
}

ReportInfo writeCompareIndex(const fs::path& dir, const std::string& out,
                             const ReportOptions& opt) {
  ReportInfo info;
  info.kind = RunKind::kCompare;
  info.out_path = out;
  const json runs = readJson(dir / "runs.json");
  if (!runs.is_array()) throw ParseError((dir / "runs.json").string(), 0, "not a JSON array");
  Bundle b;
  json meta;
  meta["kind"] = "compare";
  meta["name"] = fs::absolute(dir).lexically_normal().filename().string();
  json files = json::array();
  for (const char* f : {"runs.json", "comparison.csv", "comparison.md"})
    addIfPresent(&b, dir, f, &files);
  json entries = json::array();
  for (const json& r : runs) {
    const std::string name =
        "seed" + std::to_string(r.value("seed", 0L)) + "_" + r.value("policy", std::string());
    const fs::path sub = dir / name;
    json e = {{"dir", name}, {"report", ""}};
    if (fs::is_directory(sub)) {
      if (has(sub, "metrics.csv")) b.addText(name + "/metrics.csv", readText(sub / "metrics.csv"));
      if (opt.run_reports && has(sub, "steps.csv")) {
        ReportOptions o = opt;
        const ReportInfo ri =
            writeRunReport(sub, (sub / "report.html").string(), RunKind::kExplore, o);
        for (const std::string& n : ri.notes) info.notes.push_back(name + ": " + n);
      }
      if (has(sub, "report.html")) e["report"] = name + "/report.html";
    } else {
      info.notes.push_back(name + ": directory missing");
    }
    entries.push_back(e);
  }
  meta["runs"] = entries;
  meta["files"] = files;
  meta["notes"] = info.notes;
  b.addText("meta.json", meta.dump());
  const std::string html =
      pageFor(asset("index.html"), asset("index.js"),
              "csqmi compare: " + meta["name"].get<std::string>(), b, false, &info.data_bytes);
  writeHtml(out, html);
  info.bytes = html.size();
  return info;
}

}  // namespace

const char* toString(RunKind kind) {
  switch (kind) {
    case RunKind::kExplore:
      return "explore";
    case RunKind::kPlan:
      return "plan";
    case RunKind::kCompare:
      return "compare";
  }
  return "?";
}

RunKind detectRunKind(const std::string& run_dir) {
  const fs::path d(run_dir);
  if (!fs::is_directory(d)) throw InvalidArgument(run_dir + ": not a directory");
  if (has(d, "runs.json")) return RunKind::kCompare;
  if (has(d, "steps.csv") && has(d, "metrics.csv")) return RunKind::kExplore;
  if (has(d, "candidates.csv") && has(d, "summary.json")) return RunKind::kPlan;
  throw InvalidArgument(run_dir +
                        ": not a csqmi run directory (no runs.json: compare; no steps.csv and "
                        "metrics.csv: explore; no candidates.csv and summary.json: plan)");
}

ReportInfo writeReport(const std::string& run_dir, const std::string& out_html,
                       const ReportOptions& options) {
  const RunKind kind = detectRunKind(run_dir);
  const fs::path d(run_dir);
  std::string out = out_html;
  if (out.empty()) out = (d / (kind == RunKind::kCompare ? "index.html" : "report.html")).string();
  if (kind == RunKind::kCompare) return writeCompareIndex(d, out, options);
  return writeRunReport(d, out, kind, options);
}

std::vector<MapCounts> dumpCounts(const std::string& run_dir, std::optional<double> t_s) {
  const RunKind kind = detectRunKind(run_dir);
  if (kind == RunKind::kCompare) {
    throw InvalidArgument(run_dir + ": a compare directory has no single map (ask a run's own)");
  }
  const fs::path d(run_dir);
  const json summary = has(d, "summary.json") ? readJson(d / "summary.json") : json::object();
  bool replay = false;
  std::vector<std::string> notes;
  const sim::MapHistory h = runMap(d, kind, summary, &replay, &notes);
  std::vector<MapCounts> rows;
  auto row = [&](double t, double at) {
    const sim::MapHistory::Counts c = h.countsAt(at);
    rows.push_back({t, c.known, c.occupied});
  };
  // A static map (no replay) is the same at every time.
  const double inf = std::numeric_limits<double>::infinity();
  if (t_s) {
    row(*t_s, replay ? *t_s : inf);
  } else if (!replay) {
    row(h.times_s.empty() ? 0.0 : h.times_s.front(), inf);
  } else {
    // Incrementally: each recording time's counts (the same rule as countsAt).
    std::vector<uint8_t> occ(h.keys.size(), 0);
    std::vector<std::vector<uint32_t>> known_by_time(h.times_s.size());
    for (size_t i = 0; i < h.keys.size(); ++i)
      known_by_time[h.known_at[i]].push_back(static_cast<uint32_t>(i));
    size_t known = 0, occupied = 0, f = 0;
    for (size_t ti = 0; ti < h.times_s.size(); ++ti) {
      for (uint32_t i : known_by_time[ti]) {
        ++known;
        occ[i] = h.first_occupied[i];
        occupied += occ[i];
      }
      for (; f < h.flip_cell.size() && h.flip_at[f] == ti; ++f) {
        const uint32_t c = h.flip_cell[f];
        occupied -= occ[c];
        occ[c] ^= 1;
        occupied += occ[c];
      }
      rows.push_back({h.times_s[ti], known, occupied});
    }
  }
  return rows;
}

}  // namespace csqmi::report
