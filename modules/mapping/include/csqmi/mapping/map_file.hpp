#pragma once
/// @file csqmi's own binary map file (.csqmi): exact round trip of resolution, occupancy
/// parameters and every known cell's log-odds.
///
/// Layout (little-endian): magic "CSQMIMAP", u32 version (1), f64 resolution, f64 prob_hit,
/// prob_miss, clamp_min, clamp_max, occupied_threshold, u64 block count, u64 known-cell count, then
/// per block: i32 bx, by, bz, u64[8] bitmask of known cells, f32 log-odds of each known cell in
/// cell order; finally u32 CRC-32 (IEEE) of all preceding bytes.
#include <string>

#include "csqmi/mapping/occupancy_map.hpp"

namespace csqmi::mapping {

/// Writes the map atomically (temporary file + rename). Throws IoError on failure.
void saveMap(const OccupancyMap& map, const std::string& path);

/// Reads a map. Throws IoError when the file cannot be read and ParseError (naming the file and
/// the byte offset) when it is malformed, truncated, of another version, or fails its checksum.
[[nodiscard]] OccupancyMap loadMap(const std::string& path);

/// CRC-32 (IEEE 802.3, as zlib's crc32) of a byte range, continuing from `crc`.
[[nodiscard]] uint32_t crc32(const void* data, size_t size, uint32_t crc = 0);

}  // namespace csqmi::mapping
