#pragma once
/// @file Map import / export: OctoMap .bt (same grid alignment), PCD and PLY of occupied voxel
/// centres with a probability field, and a PNG top-down image. Every writer is atomic.
#include <string>

#include "csqmi/mapping/occupancy_map.hpp"

namespace csqmi::io {

/// Writes an OctoMap binary tree (.bt, max-likelihood) readable by liboctomap and octovis. Cells
/// coincide with OctoMap's (key i <-> OctoMap key i + 32768). Throws OutOfRange if a known cell is
/// outside OctoMap's 16-bit key range, IoError on write failure.
void exportBt(const mapping::OccupancyMap& map, const std::string& path);

/// Reads an OctoMap .bt (or .ot OcTree) into a new map: every leaf (expanded to the finest
/// resolution) becomes a known cell, occupied leaves at the clamped-max log-odds, free leaves at
/// clamped-min (.bt stores only the max-likelihood state). `occupancy` sets the map's model.
[[nodiscard]] mapping::OccupancyMap importBt(const std::string& path,
                                             const mapping::OccupancyParams& occupancy = {});

/// Occupied voxel centres as PCD (fields x y z probability).
void exportOccupiedPcd(const mapping::OccupancyMap& map, const std::string& path);
/// Occupied voxel centres as ASCII PLY (x y z probability).
void exportOccupiedPly(const mapping::OccupancyMap& map, const std::string& path);

struct TopDownImageOptions {
  int max_pixels = 2000;  ///< longest image side; cells are merged beyond that
  int pixels_per_cell = 0;  ///< 0 = automatic (as large as fits max_pixels, at most 8)
};
/// Top-down PNG: for each (x, y) column, occupied cells coloured by height (the highest one),
/// free-only columns light grey, unknown white-ish. Returns the image size via width/height.
void writeTopDownPng(const mapping::OccupancyMap& map, const std::string& path,
                     const TopDownImageOptions& options = {}, int* width = nullptr,
                     int* height = nullptr);

}  // namespace csqmi::io
