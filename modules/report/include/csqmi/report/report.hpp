#pragma once
/// @file A run you can look at: one self-contained HTML file per run directory of `csqmi explore`,
/// `csqmi plan` or `csqmi compare` (docs/report.md).
///
/// The page needs no server and no network: its JavaScript (the template in web/ and three.js,
/// compiled into this library) is inlined through an import map of data: URLs, and the run's data
/// are one deflate-compressed, base64-encoded binary bundle inside the page (the run's CSV and
/// JSON files as they are, the map history in a delta-coded form, the ground-truth outline).
///
/// What a report shows per kind of directory:
///  - explore: a 3D view of the map (occupied voxels coloured by height, optionally free ones),
///    the ground-truth outline, the driven path, the start and every step's goal; a time slider
///    that replays the map from map_history.bin and moves the robot; the entropy and known-fraction
///    curves with a cursor; the step at that time (all its candidates coloured by score, every
///    column of steps.csv); why the run stopped. A directory without map_history.bin (an older
///    run) gets the final map (map.csqmi) only.
///  - plan: the map, the frontier clusters (clusters.csv), every candidate with its status and
///    reason, the chosen path and its sensing poses.
///  - compare: an index page linking to a report per run, with the comparison table and the
///    entropy curves of every run.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace csqmi::report {

/// What a directory holds, from the files in it.
enum class RunKind { kExplore, kPlan, kCompare };
[[nodiscard]] const char* toString(RunKind kind);
/// Throws InvalidArgument naming the directory when it is none of the three kinds.
[[nodiscard]] RunKind detectRunKind(const std::string& run_dir);

struct ReportOptions {
  /// The ground-truth world for the outline; empty: the one summary.json names (an explore run),
  /// if that file can be found.
  std::string world_path;
  /// Embed free cells too (the viewer can show them); off saves space on large maps.
  bool free_cells = true;
  /// For compare directories: also (re)write every run's report.html next to the index.
  bool run_reports = true;
};

/// What writeReport did.
struct ReportInfo {
  RunKind kind = RunKind::kExplore;
  std::string out_path;
  size_t bytes = 0;                ///< Size of the HTML file.
  size_t data_bytes = 0;           ///< Of which the embedded run data (base64).
  bool has_history = false;        ///< The map replays over time (map_history.bin was there).
  size_t cells = 0;                ///< Map cells embedded.
  std::vector<std::string> notes;  ///< What was missing or skipped (e.g. no world for the outline).
};

/// Writes the report of `run_dir` to `out_html` (default: run_dir/report.html; for a compare
/// directory run_dir/index.html). Written to a temporary and renamed. Throws InvalidArgument for
/// a directory that is not a run, ParseError / IoError naming the file for bad or unreadable
/// input.
ReportInfo writeReport(const std::string& run_dir, const std::string& out_html = "",
                       const ReportOptions& options = {});

/// The map the report draws at time t: known and occupied cells, computed from the run's
/// map_history.bin (sim::MapHistory::countsAt) or, for a directory without one, from its final
/// map. The oracle of the browser test: window.csqmiReport.state() must agree.
struct MapCounts {
  double t_s = 0.0;
  size_t known = 0, occupied = 0;
};
/// Counts at `t_s`; without `t_s`, one row per recording time of the history (or one row of
/// the final map).
[[nodiscard]] std::vector<MapCounts> dumpCounts(const std::string& run_dir,
                                                std::optional<double> t_s = std::nullopt);

}  // namespace csqmi::report
