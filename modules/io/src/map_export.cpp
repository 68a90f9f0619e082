#include "csqmi/io/map_export.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "csqmi/core/atomic_file.hpp"
#include "csqmi/core/error.hpp"
#include "csqmi/core/validate.hpp"
#include "csqmi/internal/byte_order.hpp"
#include "csqmi/internal/text.hpp"
#include "csqmi/io/image.hpp"
#include "csqmi/io/pcd.hpp"
#include "io_detail.hpp"

namespace csqmi::io {

using mapping::OccupancyMap;
using mapping::VoxelKey;

namespace {

// OctoMap's key of csqmi key 0 (tree_max_val), and its tree depth.
constexpr int32_t kOctoKeyOffset = 32768;
constexpr int kOctoDepth = 16;

std::string keyText(const VoxelKey& k) {
  return "(" + std::to_string(k.x) + ", " + std::to_string(k.y) + ", " + std::to_string(k.z) + ")";
}

std::vector<std::pair<VoxelKey, float>> sortedOccupied(const OccupancyMap& map) {
  std::vector<std::pair<VoxelKey, float>> cells;
  map.forEachOccupied([&](const VoxelKey& k, float l) { cells.emplace_back(k, l); });
  std::sort(cells.begin(), cells.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  return cells;
}

// ---- .bt / .ot parsing -------------------------------------------------------------------

struct TreeHeader {
  bool binary = false;  // .bt (2 bits per child) vs .ot (value + child mask per node)
  std::string id;
  uint64_t size = 0;  // number of nodes
  double resolution = 0.0;
  size_t data_offset = 0;
};

TreeHeader parseTreeHeader(const std::string& path, const std::vector<uint8_t>& buf) {
  static const std::string kBinaryHeader = "# Octomap OcTree binary file";
  static const std::string kFullHeader = "# Octomap OcTree file";
  const std::string_view text(reinterpret_cast<const char*>(buf.data()), buf.size());
  TreeHeader h;
  internal::LineCursor lines(text);
  auto nextLine = [&](std::string_view* line) { return lines.next(line); };
  std::string_view line;
  if (!nextLine(&line)) throw ParseError(path, 0, "empty file, expected an OctoMap header");
  if (line.substr(0, kBinaryHeader.size()) == kBinaryHeader) {
    h.binary = true;
  } else if (line.substr(0, kFullHeader.size()) == kFullHeader) {
    h.binary = false;
  } else {
    throw ParseError(path, 1,
                     "not an OctoMap file: the first line must start with '" + kBinaryHeader +
                         "' (.bt) or '" + kFullHeader + "' (.ot)");
  }
  bool have_id = false, have_size = false, have_res = false;
  std::vector<std::string_view> tok;
  while (true) {
    if (!nextLine(&line)) {
      throw ParseError(path, lines.lineNumber(),
                       "truncated header: the file ends without a 'data' line");
    }
    internal::splitTokens(line, &tok);
    if (tok.empty() || tok[0].front() == '#') continue;
    if (tok[0] == "data") {
      if (tok.size() != 1)
        throw ParseError(path, lines.lineNumber(), "'data' must stand alone on its line");
      h.data_offset = lines.position();
      break;
    }
    if (tok.size() != 2) {
      throw ParseError(path, lines.lineNumber(),
                       "expected '<keyword> <value>' (id, size, res or data), found " +
                           std::to_string(tok.size()) + " tokens");
    }
    if (tok[0] == "id") {
      h.id = std::string(tok[1]);
      have_id = true;
    } else if (tok[0] == "size") {
      if (!internal::parseNumber(tok[1], &h.size)) {
        throw ParseError(path, lines.lineNumber(),
                         "size " + internal::quoted(tok[1]) + " is not a whole number");
      }
      have_size = true;
    } else if (tok[0] == "res") {
      if (!internal::parseNumber(tok[1], &h.resolution) || !std::isfinite(h.resolution) ||
          !(h.resolution > 0.0)) {
        throw ParseError(path, lines.lineNumber(),
                         "res " + internal::quoted(tok[1]) + " is not a positive finite number");
      }
      have_res = true;
    } else {
      throw ParseError(path, lines.lineNumber(),
                       "unknown header keyword " + internal::quoted(tok[0]));
    }
  }
  if (!have_id) throw ParseError(path, lines.lineNumber(), "header has no 'id' line");
  if (!have_size) throw ParseError(path, lines.lineNumber(), "header has no 'size' line");
  if (!have_res) throw ParseError(path, lines.lineNumber(), "header has no 'res' line");
  if (!h.binary && h.id != "OcTree") {
    throw ParseError(
        path, 0,
        "unsupported tree type " + internal::quoted(h.id) + " in a .ot file (only OcTree is read)");
  }
  return h;
}

// A leaf: lower corner in OctoMap keys, depth (16 = one finest cell), log-odds.
struct Leaf {
  uint32_t key[3];
  int depth;
  float log_odds;
};

class TreeDataParser {
 public:
  TreeDataParser(const std::string& path, const std::vector<uint8_t>& buf, size_t offset,
                 float occupied, float free)
      : path_(path), buf_(buf), pos_(offset), occupied_(occupied), free_(free) {}

  void parseBinary(std::vector<Leaf>* leaves) {
    leaves_ = leaves;
    nodes_ = 1;  // the root
    const uint32_t root[3] = {0, 0, 0};
    binaryNode(root, 0);
  }
  void parseFull(std::vector<Leaf>* leaves) {
    leaves_ = leaves;
    const uint32_t root[3] = {0, 0, 0};
    fullNode(root, 0);
  }
  [[nodiscard]] uint64_t nodes() const { return nodes_; }
  [[nodiscard]] size_t pos() const { return pos_; }

 private:
  void need(size_t n, const char* what) const {
    if (buf_.size() - pos_ < n) {
      throw ParseError(path_, 0,
                       std::string("truncated tree data: ") + what + " at byte offset " +
                           std::to_string(pos_) + " needs " + std::to_string(n) +
                           " bytes, the file has " + std::to_string(buf_.size() - pos_) + " left");
    }
  }
  static void childCorner(const uint32_t* parent, int child_depth, int i, uint32_t* out) {
    const uint32_t half = uint32_t{1} << (kOctoDepth - child_depth);
    for (int a = 0; a < 3; ++a) out[a] = parent[a] + (((i >> a) & 1) ? half : 0u);
  }
  void corrupt(int depth) const {
    throw ParseError(path_, 0,
                     "corrupt tree data at byte offset " + std::to_string(pos_) +
                         ": a node at depth " + std::to_string(depth) +
                         " has children (the deepest level is " + std::to_string(kOctoDepth) + ")");
  }

  // .bt: two bytes per inner node, 2 bits per child (01 occupied leaf, 10 free leaf, 11 inner,
  // 00 unknown), children 0-3 in the first byte; then the inner children, recursively in order.
  void binaryNode(const uint32_t* corner, int depth) {
    need(2, "node");
    const unsigned bits = buf_[pos_] | (static_cast<unsigned>(buf_[pos_ + 1]) << 8);
    pos_ += 2;
    const int child_depth = depth + 1;
    for (int i = 0; i < 8; ++i) {
      const unsigned s = (bits >> (2 * i)) & 3u;
      if (s == 0) continue;
      ++nodes_;
      if (s == 3) continue;
      Leaf leaf;
      childCorner(corner, child_depth, i, leaf.key);
      leaf.depth = child_depth;
      leaf.log_odds = s == 2 ? occupied_ : free_;
      leaves_->push_back(leaf);
    }
    for (int i = 0; i < 8; ++i) {
      if (((bits >> (2 * i)) & 3u) != 3u) continue;
      if (child_depth == kOctoDepth) corrupt(child_depth);
      uint32_t c[3];
      childCorner(corner, child_depth, i, c);
      binaryNode(c, child_depth);
    }
  }

  // .ot: per node f32 log-odds and a child mask byte, then the children recursively.
  void fullNode(const uint32_t* corner, int depth) {
    need(5, "node");
    const float value = internal::loadLe<float>(&buf_[pos_]);
    const unsigned mask = buf_[pos_ + 4];
    if (!std::isfinite(value)) {
      throw ParseError(path_, 0,
                       "node at byte offset " + std::to_string(pos_) + " has a non-finite value");
    }
    pos_ += 5;
    ++nodes_;
    if (mask == 0) {
      Leaf leaf{{corner[0], corner[1], corner[2]}, depth, value};
      leaves_->push_back(leaf);
      return;
    }
    if (depth == kOctoDepth) {
      pos_ -= 5;
      corrupt(depth);
    }
    for (int i = 0; i < 8; ++i) {
      if (((mask >> i) & 1u) == 0) continue;
      uint32_t c[3];
      childCorner(corner, depth + 1, i, c);
      fullNode(c, depth + 1);
    }
  }

  const std::string& path_;
  const std::vector<uint8_t>& buf_;
  size_t pos_;
  float occupied_, free_;
  std::vector<Leaf>* leaves_ = nullptr;
  uint64_t nodes_ = 0;
};

// ---- top-down image ---------------------------------------------------------------------

int64_t ceilDiv(int64_t a, int64_t b) { return (a + b - 1) / b; }

}  // namespace

void exportBt(const OccupancyMap& map, const std::string& path) {
  const mapping::OccupancyParams& p = map.config().occupancy;
  const float threshold = map.logOddsParams().occupied;
  // Check the whole map before touching the file system.
  map.forEachKnown([&](const VoxelKey& k, float) {
    for (int a = 0; a < 3; ++a) {
      if (k[a] < -kOctoKeyOffset || k[a] >= kOctoKeyOffset) {
        const Eigen::Vector3d c = map.keyToCenter(k);
        std::ostringstream os;
        os << path << ": cell " << keyText(k) << " (centre " << c.x() << ", " << c.y() << ", "
           << c.z() << " m) is outside OctoMap's 16-bit key range [-32768, 32767]";
        throw OutOfRange(os.str());
      }
    }
  });
  octomap::OcTree tree(map.resolution());
  tree.setClampingThresMin(p.clamp_min);
  tree.setClampingThresMax(p.clamp_max);
  tree.setOccupancyThres(p.occupied_threshold);
  map.forEachKnown([&](const VoxelKey& k, float l) {
    // OctoMap calls l >= threshold occupied, csqmi l > threshold: keep a cell exactly at the
    // threshold free by storing the next float below it.
    const float v = l == threshold ? std::nextafter(l, -std::numeric_limits<float>::infinity()) : l;
    const octomap::OcTreeKey key(static_cast<octomap::key_type>(k.x + kOctoKeyOffset),
                                 static_cast<octomap::key_type>(k.y + kOctoKeyOffset),
                                 static_cast<octomap::key_type>(k.z + kOctoKeyOffset));
    tree.setNodeValue(key, v, /*lazy_eval=*/true);
  });
  tree.updateInnerOccupancy();
  // The .bt data is max-likelihood and pruned (what writeBinary would do itself).
  tree.toMaxLikelihood();
  tree.prune();
  // liboctomap's writeBinary / writeBinaryConst print " done." on stderr (Debian builds it
  // without NDEBUG), into the caller's output. The same bytes without it: writeBinaryConst's
  // header, then the node stream of writeBinaryNode (a header template, silent).
  writeFileAtomically(path, [&](std::ostream& os) {
    os << "# Octomap OcTree binary file\n"
       << "# (feel free to add / change comments, but leave the first line as it is!)\n#\n"
       << "id " << tree.getTreeType() << "\n"
       << "size " << tree.size() << "\n"
       << "res " << tree.getResolution() << "\n"
       << "data\n";
    if (tree.getRoot() != nullptr) tree.writeBinaryNode(os, tree.getRoot());
  });
}

OccupancyMap importBt(const std::string& path, const mapping::OccupancyParams& occupancy,
                      uint64_t max_cells) {
  occupancy.validate();
  const std::vector<uint8_t> buf = detail::readWholeFile(path);
  const TreeHeader h = parseTreeHeader(path, buf);
  mapping::MapConfig config;
  config.resolution_m = h.resolution;
  config.occupancy = occupancy;
  OccupancyMap map(config);
  if (h.size == 0) return map;
  const mapping::LogOddsParams lo(occupancy);
  std::vector<Leaf> leaves;
  TreeDataParser parser(path, buf, h.data_offset, lo.max, lo.min);
  if (h.binary) {
    parser.parseBinary(&leaves);
  } else {
    parser.parseFull(&leaves);
  }
  if (parser.nodes() != h.size) {
    throw ParseError(path, 0,
                     "the header declares " + std::to_string(h.size) + " nodes, the tree data " +
                         "holds " + std::to_string(parser.nodes()) + " (corrupt file?)");
  }
  uint64_t cells = 0;
  for (const Leaf& l : leaves) {
    const int shift = kOctoDepth - l.depth;
    cells += uint64_t{1} << (3 * shift);  // at most 8^16 per leaf: no overflow in 64 bits
    if (cells > max_cells) {
      throw OutOfRange(path + ": the tree expands to more than " + std::to_string(max_cells) +
                       " cells at the finest resolution (limit max_cells)");
    }
  }
  for (const Leaf& l : leaves) {
    const int32_t side = int32_t{1} << (kOctoDepth - l.depth);
    const int32_t x0 = static_cast<int32_t>(l.key[0]) - kOctoKeyOffset;
    const int32_t y0 = static_cast<int32_t>(l.key[1]) - kOctoKeyOffset;
    const int32_t z0 = static_cast<int32_t>(l.key[2]) - kOctoKeyOffset;
    for (int32_t z = z0; z < z0 + side; ++z) {
      for (int32_t y = y0; y < y0 + side; ++y) {
        for (int32_t x = x0; x < x0 + side; ++x) map.setLogOdds(VoxelKey(x, y, z), l.log_odds);
      }
    }
  }
  return map;
}

void exportOccupiedPcd(const OccupancyMap& map, const std::string& path) {
  const auto cells = sortedOccupied(map);
  std::vector<Eigen::Vector3f> points;
  std::vector<float> probability;
  points.reserve(cells.size());
  probability.reserve(cells.size());
  for (const auto& [k, l] : cells) {
    points.push_back(map.keyToCenter(k).cast<float>());
    probability.push_back(static_cast<float>(mapping::probabilityFromLogOdds(l)));
  }
  writePcd(path, points, probability, "probability");
}

void exportOccupiedPly(const OccupancyMap& map, const std::string& path) {
  const auto cells = sortedOccupied(map);
  std::ostringstream os;
  os.imbue(std::locale::classic());
  os << "ply\nformat ascii 1.0\ncomment csqmi occupied voxel centres, resolution "
     << map.resolution() << " m\nelement vertex " << cells.size()
     << "\nproperty float x\nproperty float y\nproperty float z\nproperty float probability\n"
        "end_header\n";
  os << std::setprecision(std::numeric_limits<float>::max_digits10);
  for (const auto& [k, l] : cells) {
    const Eigen::Vector3f c = map.keyToCenter(k).cast<float>();
    os << c.x() << ' ' << c.y() << ' ' << c.z() << ' '
       << static_cast<float>(mapping::probabilityFromLogOdds(l)) << '\n';
  }
  const std::string text = os.str();
  writeFileAtomically(path, [&](std::ostream& out) {
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
  });
}

namespace {
// A viewing frame: image right (u), image up (v) and height (h) as signed key axes.
struct View {
  int u, v, h;     // key axis of each
  int su, sv, sh;  // and its sign
  [[nodiscard]] int32_t U(const VoxelKey& k) const { return su * k[u]; }
  [[nodiscard]] int32_t V(const VoxelKey& k) const { return sv * k[v]; }
  [[nodiscard]] int32_t H(const VoxelKey& k) const { return sh * k[h]; }
};

bool viewOf(const std::string& up, View* out) {
  if (up == "+z")
    *out = {0, 1, 2, 1, 1, 1};
  else if (up == "-z")
    *out = {1, 0, 2, 1, 1, -1};
  else if (up == "+y")
    *out = {2, 0, 1, 1, 1, 1};
  else if (up == "-y")
    *out = {0, 2, 1, 1, 1, -1};
  else if (up == "+x")
    *out = {1, 2, 0, 1, 1, 1};
  else if (up == "-x")
    *out = {2, 1, 0, 1, 1, -1};
  else
    return false;
  return true;
}

void checkUpAxis(Validator* v, const std::string& up_axis) {
  View view{};
  v->check(viewOf(up_axis, &view), "up_axis",
           "must be one of +x -x +y -y +z -z (got '" + up_axis + "')");
}

// floor(h_m / res) as a key, saturated to the int32 range (the band may be infinite).
int32_t heightKey(double h_m, double res) {
  const double k = std::floor(h_m / res);
  if (!(k > std::numeric_limits<int32_t>::min())) return std::numeric_limits<int32_t>::min();
  if (!(k < std::numeric_limits<int32_t>::max())) return std::numeric_limits<int32_t>::max();
  return static_cast<int32_t>(k);
}
}  // namespace

void TopDownRasterOptions::validate() const {
  Validator v("TopDownRasterOptions");
  checkUpAxis(&v, up_axis);
  v.check(max_columns >= 0, "max_columns",
          "must be 0 (no merging) or positive (got " + std::to_string(max_columns) + ")");
  v.check(!std::isnan(band_min_m), "band_min_m", "is NaN");
  v.check(!std::isnan(band_max_m), "band_max_m", "is NaN");
  v.check(!(band_min_m > band_max_m), "band_max_m", "must not be below band_min_m");
  v.throwIfInvalid();
}

TopDownRaster rasterizeTopDown(const OccupancyMap& map, const TopDownRasterOptions& options) {
  options.validate();
  View view{};
  (void)viewOf(options.up_axis, &view);  // validate() checked it
  TopDownRaster r;
  VoxelKey klo, khi;
  if (!map.knownBounds(&klo, &khi)) return r;
  // Bounds in view coordinates (a negative sign swaps the ends).
  auto lohi = [&](int axis, int sign, int32_t* lo, int32_t* hi) {
    *lo = sign > 0 ? klo[axis] : -khi[axis];
    *hi = sign > 0 ? khi[axis] : -klo[axis];
  };
  int32_t uhi, vhi;
  lohi(view.u, view.su, &r.u_min, &uhi);
  lohi(view.v, view.sv, &r.v_min, &vhi);
  const int64_t nx = static_cast<int64_t>(uhi) - r.u_min + 1;
  const int64_t ny = static_cast<int64_t>(vhi) - r.v_min + 1;
  // The smallest merge m with ceil(n / m) <= max_columns is ceil(n / max_columns).
  const int64_t merge = options.max_columns > 0
                            ? std::max<int64_t>(1, ceilDiv(std::max(nx, ny), options.max_columns))
                            : 1;
  r.merge = static_cast<int>(merge);
  r.width = static_cast<int>(ceilDiv(nx, merge));
  r.height = static_cast<int>(ceilDiv(ny, merge));
  const size_t columns = static_cast<size_t>(r.width) * static_cast<size_t>(r.height);
  r.state.assign(columns, ColumnState::kUnknown);
  r.top.assign(columns, TopDownRaster::kNoTop);
  const auto visit = [&](const VoxelKey& k, float l) {
    const size_t i = r.index(static_cast<int>((view.U(k) - r.u_min) / merge),
                             static_cast<int>((view.V(k) - r.v_min) / merge));
    const bool occupied = map.stateOfLogOdds(l) == mapping::CellState::kOccupied;
    r.state[i] = std::max(r.state[i], occupied ? ColumnState::kOccupied : ColumnState::kFree);
    if (occupied) r.top[i] = std::max(r.top[i], view.H(k));
  };
  const bool banded = std::isfinite(options.band_min_m) || std::isfinite(options.band_max_m);
  if (!banded) {
    map.forEachKnown(visit);
    return r;
  }
  // The band as a key range along the height axis, intersected with the known bounds.
  const int32_t hlo = heightKey(options.band_min_m, map.resolution());
  const int32_t hhi = heightKey(options.band_max_m, map.resolution());
  VoxelKey blo = klo, bhi = khi;
  blo[view.h] = std::max(klo[view.h], view.sh > 0 ? hlo : -hhi);
  bhi[view.h] = std::min(khi[view.h], view.sh > 0 ? hhi : -hlo);
  if (blo[view.h] <= bhi[view.h]) map.forEachKnownInBox(blo, bhi, visit);
  return r;
}

void TopDownImageOptions::validate() const {
  Validator v("TopDownImageOptions");
  v.check(max_pixels >= 1 && max_pixels <= RgbImage::kMaxSide, "max_pixels",
          "must lie in 1.." + std::to_string(RgbImage::kMaxSide) + " (got " +
              std::to_string(max_pixels) + ")");
  v.check(pixels_per_cell >= 0 && pixels_per_cell <= 64, "pixels_per_cell",
          "must lie in 0..64 (got " + std::to_string(pixels_per_cell) + ")");
  v.check(
      pixels_per_cell <= max_pixels, "pixels_per_cell",
      "must not exceed max_pixels (" + std::to_string(max_pixels) + "): one cell would not fit");
  checkUpAxis(&v, up_axis);
  v.throwIfInvalid();
}

void writeTopDownPng(const OccupancyMap& map, const std::string& path,
                     const TopDownImageOptions& options, int* width, int* height) {
  options.validate();
  if (map.numKnown() == 0) {
    throw InvalidArgument(path + ": the map has no known cells, nothing to draw");
  }
  // Automatic scale: as many pixels per cell as fit (at most 8) when the map fits max_pixels,
  // else one pixel per merged block.
  TopDownRasterOptions ro;
  ro.up_axis = options.up_axis;
  ro.max_columns = options.pixels_per_cell > 0 ? options.max_pixels / options.pixels_per_cell
                                               : options.max_pixels;
  const TopDownRaster raster = rasterizeTopDown(map, ro);
  int64_t ppc = options.pixels_per_cell;
  if (ppc == 0) {
    ppc = raster.merge > 1 ? 1
                           : std::clamp<int64_t>(
                                 options.max_pixels / std::max(raster.width, raster.height), 1, 8);
  }
  const int64_t gw = raster.width, gh = raster.height;
  int32_t zmin = std::numeric_limits<int32_t>::max(), zmax = TopDownRaster::kNoTop;
  for (int32_t z : raster.top) {
    if (z == TopDownRaster::kNoTop) continue;
    zmin = std::min(zmin, z);
    zmax = std::max(zmax, z);
  }
  const int img_w = static_cast<int>(gw * ppc) + kColorBarGap + kColorBarWidth;
  const int img_h = static_cast<int>(gh * ppc);
  RgbImage img(img_w, img_h, 255);
  for (int64_t gy = 0; gy < gh; ++gy) {
    const int64_t row = gh - 1 - gy;  // +y up
    for (int64_t gx = 0; gx < gw; ++gx) {
      const size_t i = static_cast<size_t>(gy * gw + gx);
      uint8_t r = kTopDownUnknown[0], g = kTopDownUnknown[1], b = kTopDownUnknown[2];
      if (raster.top[i] != TopDownRaster::kNoTop) {
        const double t =
            zmax > zmin ? static_cast<double>(raster.top[i] - zmin) / (zmax - zmin) : 0.5;
        colormap(t, &r, &g, &b);
      } else if (raster.state[i] != ColumnState::kUnknown) {
        r = kTopDownFree[0];
        g = kTopDownFree[1];
        b = kTopDownFree[2];
      }
      for (int64_t dy = 0; dy < ppc; ++dy) {
        for (int64_t dx = 0; dx < ppc; ++dx) {
          img.set(static_cast<int>(gx * ppc + dx), static_cast<int>(row * ppc + dy), r, g, b);
        }
      }
    }
  }
  const int bar_x = static_cast<int>(gw * ppc) + kColorBarGap;
  for (int py = 0; py < img_h; ++py) {
    const double t = img_h > 1 ? 1.0 - static_cast<double>(py) / (img_h - 1) : 0.5;
    uint8_t r, g, b;
    colormap(t, &r, &g, &b);
    for (int px = 0; px < kColorBarWidth; ++px) img.set(bar_x + px, py, r, g, b);
  }
  writePng(path, img);
  if (width != nullptr) *width = img_w;
  if (height != nullptr) *height = img_h;
}

}  // namespace csqmi::io
