// OctoMap scan graph (.graph) reader; layout in data/fixtures/octomap/GRAPH_FORMAT.md.
#include "scan_graph.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "csqmi/core/error.hpp"
#include "csqmi/internal/byte_order.hpp"
#include "io_detail.hpp"

namespace csqmi::io::detail {

namespace {
constexpr uint64_t kVec3Bytes = 4 + 3 * 8;
constexpr uint64_t kQuatBytes = 4 + 4 * 8;
constexpr uint64_t kPoseBytes = kVec3Bytes + kQuatBytes;
constexpr uint64_t kEdgeBytes = 4 + 4 + kPoseBytes + 8;
constexpr uint64_t kMinNodeBytes = 4 + kPoseBytes + 4;

// Sequential reader that checks every read against the file size.
class BoundedReader {
 public:
  explicit BoundedReader(const std::string& path) : path_(path) {
    requireRegularFile(path);
    in_.open(path, std::ios::binary);
    if (!in_) throw IoError(path + ": cannot open for reading: " + std::strerror(errno));
    std::error_code ec;
    size_ = std::filesystem::file_size(path, ec);
    if (ec) throw IoError(path + ": cannot determine the file size: " + ec.message());
  }
  [[nodiscard]] uint64_t pos() const { return pos_; }
  [[nodiscard]] uint64_t remaining() const { return size_ - pos_; }
  [[nodiscard]] uint64_t size() const { return size_; }
  void read(void* out, uint64_t n, const std::string& what) {
    need(n, what);
    in_.read(static_cast<char*>(out), static_cast<std::streamsize>(n));
    if (static_cast<uint64_t>(in_.gcount()) != n) {
      throw IoError(path_ + ": read failed at byte offset " + std::to_string(pos_));
    }
    pos_ += n;
  }
  void skip(uint64_t n, const std::string& what) {
    need(n, what);
    pos_ += n;
    in_.seekg(static_cast<std::streamoff>(pos_));
    if (!in_) throw IoError(path_ + ": seek failed to byte offset " + std::to_string(pos_));
  }
  uint32_t u32(const std::string& what) {
    uint8_t b[4];
    read(b, 4, what);
    return internal::loadLe<uint32_t>(b);
  }
  void need(uint64_t n, const std::string& what) const {
    if (remaining() < n) {
      throw ParseError(path_, 0,
                       "truncated scan graph: " + what + " at byte offset " + std::to_string(pos_) +
                           " needs " + std::to_string(n) + " bytes, the file has " +
                           std::to_string(remaining()) + " left");
    }
  }

 private:
  const std::string& path_;
  std::ifstream in_;
  uint64_t size_ = 0;
  uint64_t pos_ = 0;
};

Pose decodePose(const std::string& path, const uint8_t* b, uint64_t offset,
                const std::string& what) {
  // vec3: i32 count, f64 x y z; quat: i32 count, f64 w x y z (the counts are ignored).
  const Eigen::Vector3d t(internal::loadLe<double>(b + 4), internal::loadLe<double>(b + 12),
                          internal::loadLe<double>(b + 20));
  const uint8_t* q = b + kVec3Bytes + 4;
  const Eigen::Quaterniond rot(internal::loadLe<double>(q), internal::loadLe<double>(q + 8),
                               internal::loadLe<double>(q + 16), internal::loadLe<double>(q + 24));
  const std::string where = what + " pose at byte offset " + std::to_string(offset);
  if (!t.allFinite() || !rot.coeffs().allFinite()) {
    throw ParseError(path, 0, where + " has a NaN or infinite value");
  }
  if (!(rot.norm() > 1e-9)) throw ParseError(path, 0, where + " has a zero quaternion");
  return poseFromFile(t, rot, where.c_str());
}
}  // namespace

ScanGraphLayout readScanGraphLayout(const std::string& path) {
  BoundedReader r(path);
  ScanGraphLayout layout;
  const uint32_t n_nodes = r.u32("node count");
  if (r.remaining() / kMinNodeBytes < n_nodes) {
    throw ParseError(path, 0,
                     "node count " + std::to_string(n_nodes) + " needs at least " +
                         std::to_string(n_nodes * kMinNodeBytes) + " bytes, the file has " +
                         std::to_string(r.remaining()) + " after it");
  }
  layout.nodes.reserve(n_nodes);
  for (uint32_t i = 0; i < n_nodes; ++i) {
    const std::string node = "node " + std::to_string(i);
    ScanGraphNode n;
    n.num_points = r.u32(node + " point count");
    n.points_offset = r.pos();
    if (r.remaining() / kVec3Bytes < n.num_points) {
      throw ParseError(path, 0,
                       "truncated scan graph: " + node + " declares " +
                           std::to_string(n.num_points) + " points (" +
                           std::to_string(n.num_points * kVec3Bytes) + " bytes) at byte offset " +
                           std::to_string(r.pos()) + ", the file has " +
                           std::to_string(r.remaining()) + " left");
    }
    r.skip(n.num_points * kVec3Bytes, node + " points");
    uint8_t pose[kPoseBytes];
    const uint64_t pose_offset = r.pos();
    r.read(pose, kPoseBytes, node + " pose");
    n.T_W_S = decodePose(path, pose, pose_offset, node);
    n.id = r.u32(node + " id");
    layout.nodes.push_back(n);
  }
  layout.num_edges = r.u32("edge count");
  const uint64_t edge_bytes = static_cast<uint64_t>(layout.num_edges) * kEdgeBytes;
  if (r.remaining() != edge_bytes) {
    throw ParseError(path, 0,
                     "edge count " + std::to_string(layout.num_edges) + " at byte offset " +
                         std::to_string(r.pos() - 4) + " needs " + std::to_string(edge_bytes) +
                         " bytes, the file has " + std::to_string(r.remaining()) + " left");
  }
  return layout;
}

std::vector<Eigen::Vector3f> readScanGraphPoints(const std::string& path,
                                                 const ScanGraphNode& node) {
  BoundedReader r(path);
  r.skip(node.points_offset, "node start");
  // Checked again before allocating: the file may have changed since the layout was read.
  r.need(node.num_points * kVec3Bytes, "points");
  std::vector<uint8_t> raw(static_cast<size_t>(node.num_points * kVec3Bytes));
  r.read(raw.data(), raw.size(), "points");
  std::vector<Eigen::Vector3f> points(node.num_points);
  for (size_t i = 0; i < points.size(); ++i) {
    const uint8_t* p = raw.data() + i * kVec3Bytes + 4;
    // OctoMap stores points as float and writes them widened to double; narrowing is exact.
    points[i] = Eigen::Vector3f(static_cast<float>(internal::loadLe<double>(p)),
                                static_cast<float>(internal::loadLe<double>(p + 8)),
                                static_cast<float>(internal::loadLe<double>(p + 16)));
  }
  return points;
}

}  // namespace csqmi::io::detail
