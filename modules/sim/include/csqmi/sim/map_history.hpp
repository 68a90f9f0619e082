#pragma once
/// @file The history of a map during a run: for every cell, the time it first became known and
/// every time it flipped between occupied and free. A compact change log (about 17 bytes per
/// known cell plus 8 per flip) from which the map's cell states at any recorded time follow; the
/// run report (csqmi report) replays it to show the map as it was.
///
/// A cell's state at time t is "the state after every record() whose time is <= t": unknown
/// before its known time, then its first state, toggled by each flip recorded at or before t.
/// Cells never become unknown again (log-odds maps only add evidence).
///
/// File format (map_history.bin, little-endian, every section naturally aligned):
///   offset 0   char[8]  "CSQMIMH1"
///          8   uint32   version (1)
///         12   uint32   header size in bytes (48)
///         16   float64  resolution_m
///         24   uint64   T, number of recording times
///         32   uint64   N, number of cells
///         40   uint64   F, number of flips
///         48   float64  times_s[T]          ascending
///              int32    key_x[N], key_y[N], key_z[N]
///              uint32   known_at[N]         index into times_s
///              uint32   flip_cell[F]        index into the cells, in time order
///              uint32   flip_at[F]          index into times_s, non-decreasing
///              uint8    first_occupied[N]   1 when the cell was occupied when it became known
#include <cstddef>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "csqmi/mapping/occupancy_map.hpp"
#include "csqmi/mapping/voxel_key.hpp"

namespace csqmi::sim {

/// Cell states of a map over time (see the file comment). Cells are in the order they became
/// known; flips in the order they happened.
struct MapHistory {
  double resolution_m = 0.1;
  std::vector<double> times_s;          ///< Recording times (only those that changed a cell).
  std::vector<mapping::VoxelKey> keys;  ///< Cell keys.
  std::vector<uint32_t> known_at;       ///< Per cell: index into times_s.
  std::vector<uint8_t> first_occupied;  ///< Per cell: 1 = occupied when it became known.
  std::vector<uint32_t> flip_cell;      ///< Per flip: the cell (index into keys).
  std::vector<uint32_t> flip_at;        ///< Per flip: index into times_s.

  /// Known and occupied cells at time `t_s` (state after every record at or before t_s).
  struct Counts {
    size_t known = 0, occupied = 0;
  };
  [[nodiscard]] Counts countsAt(double t_s) const;
  /// Per cell, 1 when it is occupied at `t_s` (known and occupied), else 0.
  [[nodiscard]] std::vector<uint8_t> occupiedAt(double t_s) const;
  /// Number of recording times at or before `t_s` (times_s is ascending).
  [[nodiscard]] size_t timesUpTo(double t_s) const;
  /// Throws ParseError (prefixed by `where`) when sizes disagree, an index is out of range,
  /// the times are not ascending, or a flip is recorded before its cell became known.
  void validate(const std::string& where = "map history") const;
};

/// Builds a MapHistory from a map's state-change log (OccupancyMap::setChangeLogging). Call
/// record() after every write batch (e.g. each integrated frame) with the simulated time; the
/// log entries it reads must still be in the map's log (trim the log no further than cursor()).
class MapHistoryRecorder {
 public:
  /// Starts recording `map` (turning its change log on if it is off). Cells already known are
  /// recorded as known at `t0_s`.
  MapHistoryRecorder(mapping::OccupancyMap& map, double t0_s = 0.0);
  /// Reads the state changes logged since the last call and records them at `t_s` (which must
  /// not be before the previous call's). Throws InvalidArgument when the log no longer covers
  /// the recorder's cursor (trimmed too far or cleared) or `t_s` goes back.
  void record(const mapping::OccupancyMap& map, double t_s);
  /// The map's change-log cursor up to which everything is recorded.
  [[nodiscard]] uint64_t cursor() const { return cursor_; }
  [[nodiscard]] const MapHistory& history() const { return history_; }

 private:
  void note(const mapping::VoxelKey& k, mapping::CellState s, uint32_t time_index);
  MapHistory history_;
  std::unordered_map<uint64_t, uint32_t> index_;  ///< packed key -> cell index
  std::vector<uint8_t> occupied_now_;             ///< Per cell: state as last recorded.
  uint64_t cursor_ = 0;
};

/// Writes the file format above atomically (IoError on failure).
void writeMapHistory(const MapHistory& history, const std::string& path);
/// Reads and validates a map_history.bin. Throws IoError (cannot open) or ParseError naming the
/// file and what is wrong (magic, version, truncated section, inconsistent content).
[[nodiscard]] MapHistory readMapHistory(const std::string& path);

}  // namespace csqmi::sim
