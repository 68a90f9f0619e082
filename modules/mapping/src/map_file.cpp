#include "csqmi/mapping/map_file.hpp"

#include <array>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "csqmi/core/atomic_file.hpp"
#include "csqmi/core/error.hpp"
#include "csqmi/internal/byte_order.hpp"

namespace csqmi::mapping {

namespace {
constexpr char kMagic[8] = {'C', 'S', 'Q', 'M', 'I', 'M', 'A', 'P'};
constexpr uint32_t kVersion = 1;

const std::array<uint32_t, 256>& crcTable() {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  return table;
}

// Little-endian byte writer into a buffer (the whole file is built in memory, then written
// atomically, so the checksum covers exactly what lands on disk).
class Writer {
 public:
  template <class T>
  void put(T v) {
    const size_t n = buf_.size();
    buf_.resize(n + sizeof(T));
    internal::storeLe<T>(v, buf_.data() + n);
  }
  void bytes(const void* p, size_t n) {
    const size_t at = buf_.size();
    buf_.resize(at + n);
    std::memcpy(buf_.data() + at, p, n);
  }
  std::vector<uint8_t>& buffer() { return buf_; }

 private:
  std::vector<uint8_t> buf_;
};

class Reader {
 public:
  Reader(const std::string& path, const std::vector<uint8_t>& data, size_t end)
      : path_(path), data_(data), end_(end) {}
  template <class T>
  T get(const char* what) {
    need(sizeof(T), what);
    const T v = internal::loadLe<T>(data_.data() + pos_);
    pos_ += sizeof(T);
    return v;
  }
  void need(size_t n, const char* what) const {
    if (end_ - pos_ < n) {
      throw ParseError(path_, 0,
                       std::string("truncated map file: ") + what + " at byte offset " +
                           std::to_string(pos_) + " needs " + std::to_string(n) + " bytes, only " +
                           std::to_string(end_ - pos_) + " remain");
    }
  }
  [[nodiscard]] size_t pos() const { return pos_; }
  [[nodiscard]] size_t remaining() const { return end_ - pos_; }

 private:
  const std::string& path_;
  const std::vector<uint8_t>& data_;
  size_t end_;
  size_t pos_ = 0;
};
}  // namespace

uint32_t crc32(const void* data, size_t size, uint32_t crc) {
  const auto& t = crcTable();
  const auto* p = static_cast<const uint8_t*>(data);
  crc = ~crc;
  for (size_t i = 0; i < size; ++i) crc = t[(crc ^ p[i]) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

void saveMap(const OccupancyMap& map, const std::string& path) {
  Writer w;
  w.bytes(kMagic, sizeof(kMagic));
  w.put<uint32_t>(kVersion);
  const MapConfig& c = map.config();
  w.put<double>(c.resolution_m);
  w.put<double>(c.occupancy.prob_hit);
  w.put<double>(c.occupancy.prob_miss);
  w.put<double>(c.occupancy.clamp_min);
  w.put<double>(c.occupancy.clamp_max);
  w.put<double>(c.occupancy.occupied_threshold);
  size_t nblocks = 0;
  map.forEachBlock([&](BlockView b) { nblocks += b.numKnown() > 0 ? 1 : 0; });
  w.put<uint64_t>(nblocks);
  w.put<uint64_t>(map.numKnown());
  map.forEachBlock([&](BlockView b) {
    if (b.numKnown() == 0) return;
    w.put<int32_t>(b.key().x);
    w.put<int32_t>(b.key().y);
    w.put<int32_t>(b.key().z);
    const float* cells = b.cells();
    std::array<uint64_t, kBlockCells / 64> mask{};
    for (int i = 0; i < kBlockCells; ++i) {
      if (isKnownLogOdds(cells[i])) mask[i / 64] |= uint64_t{1} << (i % 64);
    }
    for (uint64_t m : mask) w.put<uint64_t>(m);
    for (int i = 0; i < kBlockCells; ++i) {
      if (isKnownLogOdds(cells[i])) w.put<float>(cells[i]);
    }
  });
  const uint32_t crc = crc32(w.buffer().data(), w.buffer().size());
  w.put<uint32_t>(crc);
  writeFileAtomically(path, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(w.buffer().data()),
              static_cast<std::streamsize>(w.buffer().size()));
  });
}

OccupancyMap loadMap(const std::string& path) {
  // A directory opens as a stream on Linux and reads as an empty file: name the real problem.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw IoError(path + ": is a directory, not a map file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open map file: " + std::strerror(errno));
  std::vector<uint8_t> data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw IoError(path + ": read error");
  if (data.size() < sizeof(kMagic) || std::memcmp(data.data(), kMagic, sizeof(kMagic)) != 0) {
    throw ParseError(path, 0, "not a csqmi map file (magic 'CSQMIMAP' missing)");
  }
  if (data.size() < sizeof(kMagic) + 4 + 4) {
    throw ParseError(path, 0, "truncated map file (" + std::to_string(data.size()) + " bytes)");
  }
  const size_t body = data.size() - 4;
  const uint32_t stored_crc = internal::loadLe<uint32_t>(data.data() + body);
  Reader r(path, data, body);
  r.need(sizeof(kMagic), "magic");
  for (size_t i = 0; i < sizeof(kMagic); ++i) r.get<char>("magic");
  const uint32_t version = r.get<uint32_t>("version");
  if (version != kVersion) {
    throw ParseError(path, 0,
                     "unsupported map file version " + std::to_string(version) +
                         " (this build reads version " + std::to_string(kVersion) + ")");
  }
  const uint32_t crc = crc32(data.data(), body);
  if (crc != stored_crc) {
    throw ParseError(path, 0, "checksum mismatch (file corrupted or truncated)");
  }
  MapConfig c;
  c.resolution_m = r.get<double>("resolution");
  c.occupancy.prob_hit = r.get<double>("prob_hit");
  c.occupancy.prob_miss = r.get<double>("prob_miss");
  c.occupancy.clamp_min = r.get<double>("clamp_min");
  c.occupancy.clamp_max = r.get<double>("clamp_max");
  c.occupancy.occupied_threshold = r.get<double>("occupied_threshold");
  try {
    c.validate();
  } catch (const InvalidArgument& e) {
    throw ParseError(path, 0, std::string("invalid header: ") + e.what());
  }
  OccupancyMap map(c);
  const uint64_t nblocks = r.get<uint64_t>("block count");
  const uint64_t nknown = r.get<uint64_t>("known-cell count");
  constexpr size_t kMinBlockBytes = 12 + 8 * (kBlockCells / 64);
  if (nblocks > r.remaining() / kMinBlockBytes) {
    throw ParseError(path, 0, "block count " + std::to_string(nblocks) + " exceeds the file size");
  }
  uint64_t seen = 0;
  for (uint64_t i = 0; i < nblocks; ++i) {
    BlockKey bk;
    bk.x = r.get<int32_t>("block key");
    bk.y = r.get<int32_t>("block key");
    bk.z = r.get<int32_t>("block key");
    if (!isValidBlockKey(bk)) {
      throw ParseError(path, 0, "block key out of range at byte offset " + std::to_string(r.pos()));
    }
    std::array<uint64_t, kBlockCells / 64> mask;
    for (auto& m : mask) m = r.get<uint64_t>("block mask");
    if (map.findBlock(bk).numKnown() != 0) {
      throw ParseError(path, 0, "duplicate block at byte offset " + std::to_string(r.pos()));
    }
    map.writeBlock(bk, [&](float* cells) {
      for (int c2 = 0; c2 < kBlockCells; ++c2) {
        if (!(mask[c2 / 64] >> (c2 % 64) & 1)) continue;
        const float v = r.get<float>("cell log-odds");
        if (!std::isfinite(v)) {
          throw ParseError(path, 0,
                           "non-finite log-odds at byte offset " + std::to_string(r.pos() - 4));
        }
        cells[c2] = v;
        ++seen;
      }
    });
  }
  if (seen != nknown) {
    throw ParseError(path, 0,
                     "header declares " + std::to_string(nknown) + " known cells, blocks hold " +
                         std::to_string(seen));
  }
  if (r.remaining() != 0) {
    throw ParseError(path, 0,
                     std::to_string(r.remaining()) + " unexpected bytes after the last block");
  }
  return map;
}

}  // namespace csqmi::mapping
