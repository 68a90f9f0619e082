#pragma once
/// @file Map import / export: OctoMap .bt (same grid alignment), PCD and PLY of occupied voxel
/// centres with a probability field, and a PNG top-down image. Every writer is atomic: on any
/// failure no file (not even a partial one) is left at the target path.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "csqmi/mapping/occupancy_map.hpp"

namespace csqmi::io {

/// Writes an OctoMap binary tree (.bt, max-likelihood) readable by liboctomap and octovis. Cells
/// coincide with OctoMap's (key i <-> OctoMap key i + 32768, both spanning [i res, (i+1) res)).
/// Each known cell keeps its csqmi state (occupied iff log-odds > the map's threshold) in the
/// file. A .bt file stores only that state and the resolution, so readers apply their own
/// clamping; they see the same states provided their occupancy threshold lies between the map's
/// clamp_min and clamp_max (true for OctoMap's default 0.5 with csqmi's defaults). Throws
/// OutOfRange (naming the cell) if a known cell is outside OctoMap's 16-bit key range
/// [-32768, 32767], IoError on write failure.
void exportBt(const mapping::OccupancyMap& map, const std::string& path);

/// Default limit of importBt on the number of finest-resolution cells after expanding pruned
/// leaves (2^28 cells is about 1 GiB of map); a corrupt file must not exhaust memory.
inline constexpr uint64_t kMaxImportCells = uint64_t{1} << 28;

/// Reads an OctoMap .bt (or .ot OcTree) into a new map with the file's resolution: every leaf
/// (expanded to the finest resolution) becomes a known cell. For .bt, which stores only the
/// max-likelihood state, occupied leaves get the clamped-max log-odds of `occupancy`, free leaves
/// the clamped-min; for .ot each cell gets its node's stored log-odds. The file is parsed here
/// (not by liboctomap) so that a corrupt file is reported, never crashes: throws IoError when it
/// cannot be read, ParseError (naming the line or byte offset) for a malformed header, truncated
/// or inconsistent tree data, or an unsupported .ot tree type, and OutOfRange when the tree would
/// expand to more than `max_cells` cells.
[[nodiscard]] mapping::OccupancyMap importBt(const std::string& path,
                                             const mapping::OccupancyParams& occupancy = {},
                                             uint64_t max_cells = kMaxImportCells);

/// Occupied voxel centres as PCD (fields x y z probability, DATA binary), in key order.
/// Throws IoError on write failure.
void exportOccupiedPcd(const mapping::OccupancyMap& map, const std::string& path);
/// Occupied voxel centres as ASCII PLY (vertex properties x y z probability), in key order.
/// Throws IoError on write failure.
void exportOccupiedPly(const mapping::OccupancyMap& map, const std::string& path);

/// What a column of the map holds, seen along the up axis (ordered: a column is occupied when any
/// of its cells is, else free when any is free, else unknown).
enum class ColumnState : uint8_t { kUnknown = 0, kFree = 1, kOccupied = 2 };

/// Options of rasterizeTopDown.
struct TopDownRasterOptions {
  /// The world axis that points up, seen by the viewer (as TopDownImageOptions::up_axis).
  std::string up_axis = "+z";
  /// Longest side of the raster in columns: beyond it, square blocks of `merge` x `merge` cells
  /// form one column, with the smallest merge that fits. 0 (default): one column per cell.
  int max_columns = 0;
  /// Only cells whose height key along the up axis (signed: for "-y" the height is -y) lies in
  /// [floor(band_min_m / res), floor(band_max_m / res)] count; by default every height.
  double band_min_m = -std::numeric_limits<double>::infinity();
  double band_max_m = std::numeric_limits<double>::infinity();
  /// Throws InvalidArgument naming a bad field (up_axis, max_columns < 0, a NaN or empty band).
  void validate() const;
};

/// A top-down raster of a map: one column per cell (or block of cells) over the bounds of the
/// known cells across the viewing plane, whatever the band. For up_axis "+z", column (0, 0) holds
/// key (u_min, v_min) = (x, y) of the bottom-left corner of the known bounds and column (i, j)
/// the keys x in u_min + [i, i + 1) merge, y in v_min + [j, j + 1) merge.
struct TopDownRaster {
  static constexpr int32_t kNoTop = std::numeric_limits<int32_t>::min();
  int width = 0;   ///< Columns along the image's right axis (0: the map has no known cells).
  int height = 0;  ///< Columns along the image's up axis.
  int merge = 1;   ///< Cells per column side.
  int32_t u_min = 0, v_min = 0;  ///< Signed view keys of the first cell of column (0, 0).
  /// Row-major (u fastest), row 0 the lowest v (the bottom of a picture): the column's state
  /// over the cells in the band.
  std::vector<ColumnState> state;
  /// Per column, the highest signed height key of an occupied cell in the band; kNoTop if none.
  std::vector<int32_t> top;
  [[nodiscard]] size_t index(int u, int v) const {
    return static_cast<size_t>(v) * static_cast<size_t>(width) + static_cast<size_t>(u);
  }
};

/// Rasterises `map` seen from above (the one top-down projection of csqmi: writeTopDownPng and
/// the command line's map pictures draw from it). Throws InvalidArgument for bad options; a map
/// without known cells gives an empty raster (width 0).
[[nodiscard]] TopDownRaster rasterizeTopDown(const mapping::OccupancyMap& map,
                                             const TopDownRasterOptions& options = {});

/// Options of writeTopDownPng.
struct TopDownImageOptions {
  int max_pixels = 2000;    ///< longest side of the map part; cells are merged beyond that
  int pixels_per_cell = 0;  ///< 0 = automatic (as large as fits max_pixels, at most 8)
  /// The world axis that points up, seen by the viewer: "+z" (robot frames), or e.g. "-y" for
  /// sequences in camera convention (y down). One of +x -x +y -y +z -z. The image's right and up
  /// axes complete a right-handed frame, so the view is never mirrored: +z -> (x, y),
  /// -y -> (x, z), +y -> (z, x), +x -> (y, z), -x -> (z, y), -z -> (y, x).
  std::string up_axis = "+z";
  /// Throws InvalidArgument naming a bad field (max_pixels in 1..32768, pixels_per_cell 0..64 and
  /// at most max_pixels, up_axis).
  void validate() const;
};

/// Colours of the top-down image.
inline constexpr uint8_t kTopDownUnknown[3] = {255, 255, 255};
inline constexpr uint8_t kTopDownFree[3] = {215, 215, 215};

/// Top-down PNG (for the default up_axis "+z": +x to the right and +y up): for each (x, y) column
/// (or block of merged columns) the highest occupied cell, coloured by its height with colormap()
/// (lowest shown height at 0, highest at 1); columns with only free cells kTopDownFree, unknown
/// kTopDownUnknown. A colour bar (kColorBarWidth pixels, highest at the top) sits kColorBarGap
/// pixels right of the map. Returns the image size via width/height when given. Throws
/// InvalidArgument for bad options or a map without known cells (nothing to draw), IoError on write
/// failure.
void writeTopDownPng(const mapping::OccupancyMap& map, const std::string& path,
                     const TopDownImageOptions& options = {}, int* width = nullptr,
                     int* height = nullptr);

}  // namespace csqmi::io
