#pragma once
// Private: OctoMap .graph structure (node offsets and poses), read once to validate the file and
// then used to load one node's points at a time.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "csqmi/core/pose.hpp"

namespace csqmi::io::detail {

struct ScanGraphNode {
  uint64_t points_offset = 0;  // byte offset of the first vec3
  uint32_t num_points = 0;
  uint32_t id = 0;  // as stored; not used as a key (log2graph writes 0 for every node)
  Pose T_W_S = Pose::Identity();
};

struct ScanGraphLayout {
  std::vector<ScanGraphNode> nodes;
  uint32_t num_edges = 0;
};

// Walks the whole file, checking every count against the bytes that remain. Throws IoError or
// ParseError.
[[nodiscard]] ScanGraphLayout readScanGraphLayout(const std::string& path);

// Points of one node (sensor frame).
[[nodiscard]] std::vector<Eigen::Vector3f> readScanGraphPoints(const std::string& path,
                                                               const ScanGraphNode& node);

}  // namespace csqmi::io::detail
