#include "csqmi/io/pcd.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <limits>
#include <sstream>

#include "csqmi/core/atomic_file.hpp"
#include "csqmi/core/error.hpp"
#include "csqmi/internal/byte_order.hpp"
#include "csqmi/internal/text.hpp"
#include "io_detail.hpp"

namespace csqmi::io {

namespace {

using internal::joinTokens;
using internal::parseNumber;

// A header larger than this is not a PCD header (real ones are a few hundred bytes); the limit
// keeps a binary file without newlines from being scanned as one endless line.
constexpr size_t kMaxHeaderBytes = 1u << 20;
// Per-field COUNT limit: far above any PCL point type (SHOT has 352 + 9), far below overflow.
constexpr uint64_t kMaxFieldCount = 1u << 24;

// Canonical keyword order of the PCD specification (COLUMNS is the v0.5 name of FIELDS).
enum Keyword {
  kVersion,
  kFields,
  kSize,
  kType,
  kCount,
  kWidth,
  kHeight,
  kViewpoint,
  kPoints,
  kData
};
constexpr const char* kKeywordNames[] = {"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                         "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};

int keywordOf(std::string_view token) {
  if (token == "COLUMNS") return kFields;
  for (int k = kVersion; k <= kData; ++k) {
    if (token == kKeywordNames[k]) return k;
  }
  return -1;
}

// Header parser over a byte buffer holding (at least) the start of the file.
class HeaderParser {
 public:
  HeaderParser(const std::string& path, const uint8_t* data, size_t size, bool at_eof)
      : path_(path), text_(reinterpret_cast<const char*>(data), size), at_eof_(at_eof) {}

  // Returns false when the buffer ends before the DATA line and more of the file exists.
  // `*h` is reset first (its field vector keeps its capacity); `tokens` is scratch.
  bool parse(PcdHeader* h, std::vector<std::string_view>* tokens) {
    resetHeader(h);
    internal::LineCursor lines(text_);
    int last_keyword = -1;
    int line_of[kData + 1] = {0};
    std::vector<std::string_view>& tok = *tokens;
    std::string_view line;
    while (true) {
      if (!lines.next(&line)) {
        if (!at_eof_) return false;
        const int line_no = lines.lineNumber();
        throw ParseError(path_, 0,
                         line_no == 0 ? "empty file, expected a PCD header"
                                      : "truncated header: the file ends after line " +
                                            std::to_string(line_no) + " without a DATA line");
      }
      // A line cut by the end of the buffer may continue in the rest of the file.
      if (!lines.lineEnded() && !at_eof_) return false;
      const int line_no = lines.lineNumber();
      if (line.find('\0') != std::string_view::npos) {
        throw ParseError(path_, line_no, "binary bytes in the header (not a PCD file?)");
      }
      internal::splitTokens(line, &tok);
      if (tok.empty() || tok[0].front() == '#') continue;
      const int kw = keywordOf(tok[0]);
      if (kw < 0) {
        throw ParseError(path_, line_no, "unknown header keyword " + internal::quoted(tok[0]));
      }
      if (line_of[kw] != 0) {
        throw ParseError(path_, line_no,
                         std::string("duplicate ") + kKeywordNames[kw] + " (first at line " +
                             std::to_string(line_of[kw]) + ")");
      }
      if (kw < last_keyword) {
        throw ParseError(path_, line_no,
                         std::string(kKeywordNames[kw]) + " must come before " +
                             kKeywordNames[last_keyword] + " (line " +
                             std::to_string(line_of[last_keyword]) +
                             "); header order is VERSION FIELDS SIZE TYPE COUNT WIDTH HEIGHT "
                             "VIEWPOINT POINTS DATA");
      }
      last_keyword = kw;
      line_of[kw] = line_no;
      if (tok.size() < 2) {
        throw ParseError(path_, line_no, std::string(kKeywordNames[kw]) + " has no value");
      }
      line_no_ = line_no;
      switch (kw) {
        case kVersion:
          parseVersion(tok, h);
          break;
        case kFields:
          parseFields(tok, h);
          break;
        case kSize:
          parseSizes(tok, h);
          break;
        case kType:
          parseTypes(tok, h);
          break;
        case kCount:
          parseCounts(tok, h);
          break;
        case kWidth:
          h->width = parseU32(tok, "WIDTH");
          break;
        case kHeight:
          h->height = parseU32(tok, "HEIGHT");
          break;
        case kViewpoint:
          parseViewpoint(tok, h);
          break;
        case kPoints:
          h->points = parseSingleU64(tok, "POINTS");
          break;
        case kData:
          parseData(tok, h);
          h->data_offset = lines.position();
          h->header_lines = line_no;
          finish(line_of, h);
          return true;
      }
    }
  }

 private:
  static void resetHeader(PcdHeader* h) {
    std::vector<PcdField> fields = std::move(h->fields);
    fields.clear();
    *h = PcdHeader();
    h->fields = std::move(fields);
  }

  [[noreturn]] void fail(const std::string& problem) const {
    throw ParseError(path_, line_no_, problem);
  }

  void requireArity(const std::vector<std::string_view>& tok, const char* kw,
                    const PcdHeader& h) const {
    if (h.fields.empty()) fail(std::string(kw) + " given before FIELDS");
    if (tok.size() - 1 != h.fields.size()) {
      fail(std::string(kw) + " has " + std::to_string(tok.size() - 1) + " values but FIELDS has " +
           std::to_string(h.fields.size()));
    }
  }

  void parseVersion(const std::vector<std::string_view>& tok, PcdHeader* h) const {
    if (tok.size() != 2)
      fail("VERSION expects one value, got " + internal::quoted(joinTokens(tok, 1)));
    static const char* const kKnown[] = {"0.5", ".5", "0.6", ".6", "0.7", ".7"};
    for (const char* v : kKnown) {
      if (tok[1] == v) {
        h->version = std::string(tok[1]);
        return;
      }
    }
    fail("unsupported VERSION " + internal::quoted(tok[1]) + " (expected 0.5, 0.6 or 0.7)");
  }

  void parseFields(const std::vector<std::string_view>& tok, PcdHeader* h) const {
    for (size_t i = 1; i < tok.size(); ++i) {
      PcdField f;
      f.name = std::string(tok[i]);
      if (f.name != "_") {
        for (const PcdField& g : h->fields) {
          if (g.name == f.name)
            fail("field " + internal::quoted(f.name) + " appears twice in FIELDS");
        }
      }
      h->fields.push_back(f);
    }
  }

  void parseSizes(const std::vector<std::string_view>& tok, PcdHeader* h) const {
    requireArity(tok, "SIZE", *h);
    for (size_t i = 1; i < tok.size(); ++i) {
      int s = 0;
      if (!parseNumber(tok[i], &s) || (s != 1 && s != 2 && s != 4 && s != 8)) {
        fail("SIZE of field " + internal::quoted(h->fields[i - 1].name) + " is " +
             internal::quoted(tok[i]) + ", expected 1, 2, 4 or 8");
      }
      h->fields[i - 1].size = s;
    }
  }

  void parseTypes(const std::vector<std::string_view>& tok, PcdHeader* h) const {
    requireArity(tok, "TYPE", *h);
    for (size_t i = 1; i < tok.size(); ++i) {
      PcdField& f = h->fields[i - 1];
      if (tok[i] != "F" && tok[i] != "I" && tok[i] != "U") {
        fail("TYPE of field " + internal::quoted(f.name) + " is " + internal::quoted(tok[i]) +
             ", expected F, I or U");
      }
      f.type = tok[i][0];
      if (f.type == 'F' && f.size != 4 && f.size != 8) {
        fail("field " + internal::quoted(f.name) + " has TYPE F with SIZE " +
             std::to_string(f.size) + " (floats are 4 or 8 bytes)");
      }
    }
  }

  void parseCounts(const std::vector<std::string_view>& tok, PcdHeader* h) const {
    requireArity(tok, "COUNT", *h);
    for (size_t i = 1; i < tok.size(); ++i) {
      uint64_t c = 0;
      if (!parseNumber(tok[i], &c) || c == 0 || c > kMaxFieldCount) {
        fail("COUNT of field " + internal::quoted(h->fields[i - 1].name) + " is " +
             internal::quoted(tok[i]) + ", expected a whole number from 1 to " +
             std::to_string(kMaxFieldCount));
      }
      h->fields[i - 1].count = static_cast<int>(c);
    }
  }

  uint64_t parseSingleU64(const std::vector<std::string_view>& tok, const char* kw) const {
    uint64_t v = 0;
    if (tok.size() != 2 || !parseNumber(tok[1], &v)) {
      fail(std::string(kw) + " expects one non-negative whole number, got " +
           internal::quoted(joinTokens(tok, 1)));
    }
    return v;
  }

  uint32_t parseU32(const std::vector<std::string_view>& tok, const char* kw) const {
    const uint64_t v = parseSingleU64(tok, kw);
    if (v > std::numeric_limits<uint32_t>::max()) {
      fail(std::string(kw) + " " + std::to_string(v) + " exceeds 2^32 - 1");
    }
    return static_cast<uint32_t>(v);
  }

  void parseViewpoint(const std::vector<std::string_view>& tok, PcdHeader* h) const {
    if (tok.size() != 8) {
      fail("VIEWPOINT expects 7 numbers (tx ty tz qw qx qy qz), got " +
           std::to_string(tok.size() - 1));
    }
    for (int i = 0; i < 7; ++i) {
      double v = 0.0;
      if (!parseNumber(tok[i + 1], &v)) {
        fail("VIEWPOINT value " + std::to_string(i + 1) + " " + internal::quoted(tok[i + 1]) +
             " is not a number");
      }
      h->viewpoint[i] = v;
    }
    if (!h->viewpoint.allFinite()) {
      fail("VIEWPOINT " + joinTokens(tok, 1) + " has a non-finite value");
    }
    if (!(h->viewpoint.tail<4>().norm() > 1e-9)) {
      fail("VIEWPOINT quaternion (qw qx qy qz) = (" + joinTokens(tok, 4) +
           ") has zero norm; expected a rotation such as 1 0 0 0");
    }
    h->has_viewpoint = true;
  }

  void parseData(const std::vector<std::string_view>& tok, PcdHeader* h) const {
    if (tok.size() != 2) fail("DATA expects one of ascii, binary, binary_compressed");
    if (tok[1] == "ascii") {
      h->data = PcdDataFormat::kAscii;
    } else if (tok[1] == "binary") {
      h->data = PcdDataFormat::kBinary;
    } else if (tok[1] == "binary_compressed") {
      h->data = PcdDataFormat::kBinaryCompressed;
    } else {
      fail("DATA is " + internal::quoted(tok[1]) + ", expected ascii, binary or binary_compressed");
    }
  }

  // Cross-keyword checks once the whole header is known; reported at the line of the keyword
  // that is missing or inconsistent.
  void finish(const int* line_of, PcdHeader* h) {
    auto require = [&](int kw) {
      if (line_of[kw] == 0) {
        throw ParseError(path_, line_no_,
                         std::string("header has no ") + kKeywordNames[kw] + " line");
      }
    };
    require(kFields);
    require(kSize);
    require(kType);
    require(kWidth);
    require(kPoints);
    if (line_of[kHeight] == 0) h->height = 1;  // v0.5 files may omit HEIGHT
    uint64_t record = 0;
    for (PcdField& f : h->fields) {
      f.offset = static_cast<size_t>(record);
      record += f.bytes();
    }
    h->point_bytes = static_cast<size_t>(record);
    for (const char* axis : {"x", "y", "z"}) {
      const int i = h->fieldIndex(axis);
      if (i < 0) {
        throw ParseError(path_, line_of[kFields],
                         std::string("FIELDS has no '") + axis + "' (got " + fieldList(*h) +
                             "); x, y and z are required");
      }
      const PcdField& f = h->fields[static_cast<size_t>(i)];
      if (f.type != 'F' || f.size != 4 || f.count != 1) {
        throw ParseError(path_, line_of[kType],
                         std::string("field '") + axis + "' must be one float32 (SIZE 4 TYPE F " +
                             "COUNT 1), got SIZE " + std::to_string(f.size) + " TYPE " + f.type +
                             " COUNT " + std::to_string(f.count));
      }
    }
    const uint64_t wh = static_cast<uint64_t>(h->width) * h->height;
    if (wh != h->points) {
      throw ParseError(path_, line_of[kPoints],
                       "WIDTH * HEIGHT = " + std::to_string(h->width) + " * " +
                           std::to_string(h->height) + " = " + std::to_string(wh) +
                           " differs from POINTS " + std::to_string(h->points));
    }
  }

  static std::string fieldList(const PcdHeader& h) {
    std::string s;
    for (const PcdField& f : h.fields) s += (s.empty() ? "" : " ") + f.name;
    return s;
  }

  const std::string& path_;
  std::string_view text_;
  bool at_eof_;
  int line_no_ = 0;
};

PcdHeader parseHeaderFrom(const std::string& path, const std::vector<uint8_t>& buf, bool at_eof,
                          bool* complete) {
  PcdHeader h;
  std::vector<std::string_view> tokens;
  HeaderParser parser(path, buf.data(), buf.size(), at_eof);
  *complete = parser.parse(&h, &tokens);
  return h;
}

Pose viewpointPose(const PcdHeader& h) {
  // The header parser has already rejected non-finite values and zero quaternions, so this
  // cannot throw (and needs no per-call message string).
  const auto& v = h.viewpoint;
  return detail::poseFromFile(Eigen::Vector3d(v[0], v[1], v[2]),
                              Eigen::Quaterniond(v[3], v[4], v[5], v[6]), "PCD VIEWPOINT");
}

void readAscii(const std::string& path, const uint8_t* data, size_t size, const PcdHeader& h,
               std::vector<Eigen::Vector3f>* points) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  size_t elems = 0;
  for (const PcdField& f : h.fields) elems += static_cast<size_t>(f.count);
  // Every value of a point takes at least one character and a separator, so a header that
  // declares more values per point than the data section has bytes is rejected here, before the
  // per-value table below is allocated (COUNT allows 2^24 per field, FIELDS any number).
  const size_t remaining = size - h.data_offset;
  if (h.points > 0 && elems > remaining / 2 + 1) {
    throw ParseError(path, 0,
                     "truncated data: the header declares " + std::to_string(elems) +
                         " values per point (FIELDS / COUNT) but only " +
                         std::to_string(remaining) + " bytes of point data follow");
  }
  // Element index of x, y, z within a line, and which elements must be numbers.
  size_t xyz_elem[3] = {0, 0, 0};
  // (With POINTS 0 no line may follow: the loop below rejects the first one before using these.)
  std::vector<uint8_t> check(h.points > 0 ? elems : 0, 0);
  if (h.points > 0) {
    size_t e = 0;
    for (const PcdField& f : h.fields) {
      if (f.name == "x") xyz_elem[0] = e;
      if (f.name == "y") xyz_elem[1] = e;
      if (f.name == "z") xyz_elem[2] = e;
      for (int c = 0; c < f.count; ++c) check[e + static_cast<size_t>(c)] = f.name != "_";
      e += static_cast<size_t>(f.count);
    }
  }
  // Each point needs at least 2 bytes per element, so this bounds the reservation by file size.
  points->clear();  // the vector may hold an earlier cloud (readPcdInto)
  points->reserve(std::min<size_t>(h.points, remaining / (2 * std::max<size_t>(elems, 1)) + 1));
  std::vector<std::string_view> tok;
  internal::LineCursor lines(text, h.data_offset, h.header_lines);
  std::string_view line;
  while (lines.next(&line)) {
    const int line_no = lines.lineNumber();
    internal::splitTokens(line, &tok);
    if (tok.empty()) continue;
    if (points->size() >= h.points) {
      throw ParseError(
          path, line_no,
          "more points than the " + std::to_string(h.points) + " the header declares (POINTS)");
    }
    if (tok.size() != elems) {
      throw ParseError(path, line_no,
                       "point " + std::to_string(points->size()) + " has " +
                           std::to_string(tok.size()) + " values, the header declares " +
                           std::to_string(elems) + " per point");
    }
    Eigen::Vector3f p;
    for (size_t e = 0; e < elems; ++e) {
      if (!check[e]) continue;
      double d;
      if (!parseNumber(tok[e], &d)) {
        throw ParseError(path, line_no,
                         "value " + std::to_string(e + 1) + " " + internal::quoted(tok[e]) +
                             " of point " + std::to_string(points->size()) + " is not a number");
      }
    }
    for (int a = 0; a < 3; ++a) {
      // Parsed as float directly (not via double) so the value is rounded once, like PCL's.
      if (!parseNumber(tok[xyz_elem[a]], &p[a])) {
        // from_chars reports out-of-range floats (e.g. 1e60) as errors; PCL saturates them.
        throw ParseError(path, line_no,
                         "coordinate " + internal::quoted(tok[xyz_elem[a]]) + " of point " +
                             std::to_string(points->size()) + " does not fit a float32");
      }
    }
    points->push_back(p);
  }
  if (points->size() != h.points) {
    throw ParseError(path, 0,
                     "file holds " + std::to_string(points->size()) +
                         " points, the header declares " + std::to_string(h.points) + " (POINTS)");
  }
}

void truncatedData(const std::string& path, size_t have, const PcdHeader& h, uint64_t need) {
  throw ParseError(path, 0,
                   "truncated data: file holds " + std::to_string(have) +
                       " bytes of point data, header declares " + std::to_string(h.points) +
                       " points needing " + std::to_string(need) + " bytes");
}

uint64_t dataBytes(const std::string& path, const PcdHeader& h) {
  uint64_t need = 0;
  if (!detail::mulChecked(h.points, h.point_bytes, &need)) {
    throw ParseError(path, 0,
                     "POINTS " + std::to_string(h.points) + " times " +
                         std::to_string(h.point_bytes) + " bytes per point overflows");
  }
  return need;
}

// Binary records whose first 12 bytes are float32 x, y, z (FIELDS x y z, as csqmi and PCL write
// PointXYZ): on a little-endian host such a data section is the memory of a packed
// std::vector<Eigen::Vector3f>, so it is read straight into it.
bool isPackedXyz(const PcdHeader& h) {
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
  static_assert(sizeof(Eigen::Vector3f) == 12, "Eigen::Vector3f must be three packed floats");
  return h.point_bytes == 12 && h.fields[static_cast<size_t>(h.fieldIndex("x"))].offset == 0 &&
         h.fields[static_cast<size_t>(h.fieldIndex("y"))].offset == 4 &&
         h.fields[static_cast<size_t>(h.fieldIndex("z"))].offset == 8;
#else
  (void)h;
  return false;
#endif
}

// Sizes the point vector without copying old points (clear first) or zero-filling new ones
// (Eigen's default constructor leaves the coefficients uninitialised).
void resizePoints(std::vector<Eigen::Vector3f>* points, size_t n) {
  points->clear();
  points->resize(n);
}

// `prefix` holds the file's first `prefix_size` bytes (at least the header).
void readBinary(const std::string& path, const detail::InputFile& file, const uint8_t* prefix,
                size_t prefix_size, const PcdHeader& h, detail::ByteBuffer* chunk,
                std::vector<Eigen::Vector3f>* points) {
  const uint64_t have = file.size() - h.data_offset;
  const uint64_t need = dataBytes(path, h);
  if (have < need) truncatedData(path, static_cast<size_t>(have), h, need);
  resizePoints(points, h.points);
  if (need == 0) return;
  if (isPackedXyz(h)) {
    auto* dst = reinterpret_cast<uint8_t*>(points->data());
    const size_t in_prefix = std::min<size_t>(need, prefix_size - h.data_offset);
    std::memcpy(dst, prefix + h.data_offset, in_prefix);
    file.readAt(h.data_offset + in_prefix, dst + in_prefix, need - in_prefix);
    return;
  }
  // Any other record layout: a chunk of records at a time through a bounded buffer.
  const size_t ox = h.fields[static_cast<size_t>(h.fieldIndex("x"))].offset;
  const size_t oy = h.fields[static_cast<size_t>(h.fieldIndex("y"))].offset;
  const size_t oz = h.fields[static_cast<size_t>(h.fieldIndex("z"))].offset;
  constexpr size_t kChunkBytes = size_t{1} << 20;
  const size_t per_chunk = std::max<size_t>(1, kChunkBytes / h.point_bytes);
  for (size_t first = 0; first < h.points; first += per_chunk) {
    const size_t n = std::min(per_chunk, h.points - first);
    chunk->resizeUninitialized(n * h.point_bytes);
    file.readAt(h.data_offset + first * h.point_bytes, chunk->data(), chunk->size());
    const uint8_t* base = chunk->data();
    Eigen::Vector3f* out = points->data() + first;
    for (size_t i = 0; i < n; ++i) {
      const uint8_t* rec = base + i * h.point_bytes;
      out[i] = Eigen::Vector3f(internal::loadLe<float>(rec + ox), internal::loadLe<float>(rec + oy),
                               internal::loadLe<float>(rec + oz));
    }
  }
}

void readBinaryCompressed(const std::string& path, const uint8_t* data, size_t size,
                          const PcdHeader& h, detail::ByteBuffer* raw_buffer,
                          std::vector<Eigen::Vector3f>* points) {
  const size_t have = size - h.data_offset;
  const uint64_t need = dataBytes(path, h);
  if (have < 8) {
    throw ParseError(path, 0,
                     "truncated data: file holds " + std::to_string(have) +
                         " bytes after the header, binary_compressed needs at least 8 (compressed "
                         "and uncompressed sizes)");
  }
  const uint8_t* base = data + h.data_offset;
  const uint32_t compressed = internal::loadLe<uint32_t>(base);
  const uint32_t uncompressed = internal::loadLe<uint32_t>(base + 4);
  if (compressed > have - 8) {
    throw ParseError(path, 0,
                     "corrupt binary_compressed data: compressed size " +
                         std::to_string(compressed) + " exceeds the " + std::to_string(have - 8) +
                         " bytes that follow");
  }
  if (uncompressed != need) {
    throw ParseError(
        path, 0,
        "corrupt binary_compressed data: uncompressed size " + std::to_string(uncompressed) +
            " differs from the " + std::to_string(need) + " bytes the header declares (" +
            std::to_string(h.points) + " points of " + std::to_string(h.point_bytes) + " bytes)");
  }
  // Checked before allocating: a tiny file must not make us allocate gigabytes.
  if (static_cast<uint64_t>(compressed) * kLzfMaxExpansion < uncompressed) {
    throw ParseError(path, 0,
                     "corrupt binary_compressed data: " + std::to_string(compressed) +
                         " compressed bytes cannot expand to " + std::to_string(uncompressed) +
                         " (LZF expands at most " + std::to_string(kLzfMaxExpansion) + "x)");
  }
  raw_buffer->resizeUninitialized(uncompressed);  // every byte is written by the decoder
  const uint8_t* raw = raw_buffer->data();
  if (!lzfDecompress(base + 8, compressed, raw_buffer->data(), uncompressed)) {
    throw ParseError(path, 0,
                     "corrupt binary_compressed data: LZF decompression of " +
                         std::to_string(compressed) + " bytes to " + std::to_string(uncompressed) +
                         " failed");
  }
  // Structure of arrays: all values of field 0, then of field 1, ...; field f starts at
  // points * offset_f and holds points * bytes_f bytes.
  const uint8_t* col[3];
  size_t stride[3];
  const char* axes[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    const PcdField& f = h.fields[static_cast<size_t>(h.fieldIndex(axes[a]))];
    col[a] = raw + h.points * f.offset;
    stride[a] = f.bytes();
  }
  resizePoints(points, h.points);
  Eigen::Vector3f* out = points->data();
  if (stride[0] == 4 && stride[1] == 4 && stride[2] == 4) {
    // The common case (one float per field): three dense columns, interleaved.
    for (size_t i = 0; i < h.points; ++i) {
      out[i] = Eigen::Vector3f(internal::loadLe<float>(col[0] + 4 * i),
                               internal::loadLe<float>(col[1] + 4 * i),
                               internal::loadLe<float>(col[2] + 4 * i));
    }
    return;
  }
  for (size_t i = 0; i < h.points; ++i) {
    out[i] = Eigen::Vector3f(internal::loadLe<float>(col[0] + i * stride[0]),
                             internal::loadLe<float>(col[1] + i * stride[1]),
                             internal::loadLe<float>(col[2] + i * stride[2]));
  }
}

// The first read: enough for any ordinary header, and for small files the whole file.
constexpr size_t kFirstReadBytes = size_t{64} << 10;

}  // namespace

struct PcdReadBuffers::Impl {
  detail::ByteBuffer file;  // the file's bytes (only the first ones for binary data)
  detail::ByteBuffer raw;   // decompressed binary_compressed data, or a chunk of binary records
  std::vector<std::string_view> tokens;
  PcdHeader header;  // scratch for detail::scratchHeader
};

PcdHeader& detail::scratchHeader(PcdReadBuffers& buffers) { return buffers.impl().header; }
Pose detail::pcdViewpointPose(const PcdHeader& header) { return viewpointPose(header); }

PcdReadBuffers::PcdReadBuffers() : impl_(std::make_unique<Impl>()) {}
PcdReadBuffers::~PcdReadBuffers() = default;
PcdReadBuffers::PcdReadBuffers(PcdReadBuffers&&) noexcept = default;
PcdReadBuffers& PcdReadBuffers::operator=(PcdReadBuffers&&) noexcept = default;
size_t PcdReadBuffers::capacityBytes() const {
  return impl_ ? impl_->file.capacity() + impl_->raw.capacity() : 0;
}

namespace {

void readPcdWith(const std::string& path, PcdHeader* header, std::vector<Eigen::Vector3f>* points,
                 PcdReadBuffers::Impl& b) {
  const detail::InputFile file(path);
  const uint64_t file_size = file.size();
  // The header from a bounded prefix: a huge file without a DATA line fails fast.
  size_t have = static_cast<size_t>(std::min<uint64_t>(file_size, kFirstReadBytes));
  b.file.resizeUninitialized(have);
  file.readAt(0, b.file.data(), have);
  bool complete =
      HeaderParser(path, b.file.data(), have, have == file_size).parse(header, &b.tokens);
  if (!complete) {
    const size_t n = static_cast<size_t>(std::min<uint64_t>(file_size, kMaxHeaderBytes));
    if (n > have) {
      b.file.resizeKeep(n);
      file.readAt(have, b.file.data() + have, n - have);
      have = n;
      complete =
          HeaderParser(path, b.file.data(), have, have == file_size).parse(header, &b.tokens);
    }
    if (!complete) {
      throw ParseError(path, 0,
                       "no DATA line in the first " + std::to_string(kMaxHeaderBytes) +
                           " bytes (not a PCD file?)");
    }
  }
  const PcdHeader& h = *header;
  if (h.data == PcdDataFormat::kBinary) {
    readBinary(path, file, b.file.data(), have, h, &b.raw, points);
    return;
  }
  // ascii and binary_compressed parse the whole file from memory.
  if (file_size > std::numeric_limits<size_t>::max()) throw IoError(path + ": file too large");
  const size_t size = static_cast<size_t>(file_size);
  if (size > have) {
    b.file.resizeKeep(size);
    file.readAt(have, b.file.data() + have, size - have);
  }
  if (h.data == PcdDataFormat::kAscii) {
    readAscii(path, b.file.data(), size, h, points);
  } else {
    readBinaryCompressed(path, b.file.data(), size, h, &b.raw, points);
  }
}

std::string formatDouble(double v) {
  std::ostringstream os;
  os.imbue(std::locale::classic());
  os << std::setprecision(std::numeric_limits<double>::max_digits10) << v;
  return os.str();
}

bool isPlainWord(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s) {
    const bool ok =
        (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    if (!ok) return false;
  }
  return true;
}

}  // namespace

int PcdHeader::fieldIndex(const std::string& name) const {
  for (size_t i = 0; i < fields.size(); ++i) {
    if (fields[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

PcdHeader readPcdHeader(const std::string& path) {
  // Read a growing prefix: the header is usually well under 4 KiB, the data may be gigabytes.
  for (size_t n = 4096;; n *= 4) {
    bool at_eof = false;
    const std::vector<uint8_t> buf = detail::readFilePrefix(path, n, &at_eof);
    bool complete = false;
    PcdHeader h = parseHeaderFrom(path, buf, at_eof, &complete);
    if (complete) return h;
    if (n >= kMaxHeaderBytes) {
      throw ParseError(path, 0,
                       "no DATA line in the first " + std::to_string(kMaxHeaderBytes) +
                           " bytes (not a PCD file?)");
    }
  }
}

PcdCloud readPcd(const std::string& path) {
  PcdCloud cloud;
  readPcdInto(path, &cloud, nullptr);
  return cloud;
}

void readPcdInto(const std::string& path, PcdHeader* header, std::vector<Eigen::Vector3f>* points,
                 PcdReadBuffers* buffers) {
  if (header == nullptr || points == nullptr) {
    throw InvalidArgument(path + ": readPcdInto got a null header or point vector");
  }
  if (buffers != nullptr) {
    readPcdWith(path, header, points, buffers->impl());
  } else {
    PcdReadBuffers::Impl local;
    readPcdWith(path, header, points, local);
  }
}

void readPcdInto(const std::string& path, PcdCloud* cloud, PcdReadBuffers* buffers) {
  if (cloud == nullptr) throw InvalidArgument(path + ": readPcdInto got a null cloud");
  readPcdInto(path, &cloud->header, &cloud->points, buffers);
  cloud->T_W_S = viewpointPose(cloud->header);
}

void writePcd(const std::string& path, const std::vector<Eigen::Vector3f>& points,
              const std::vector<float>& extra, const std::string& extra_name,
              const Pose& viewpoint) {
  const bool has_extra = !extra_name.empty();
  if (!has_extra && !extra.empty()) {
    throw InvalidArgument(path + ": writePcd got " + std::to_string(extra.size()) +
                          " extra values but no extra_name");
  }
  if (has_extra) {
    if (!isPlainWord(extra_name) || extra_name == "x" || extra_name == "y" || extra_name == "z") {
      throw InvalidArgument(path + ": writePcd extra_name " + internal::quoted(extra_name) +
                            " must be a word of letters, digits or '_' other than x, y, z");
    }
    if (extra.size() != points.size()) {
      throw InvalidArgument(path + ": writePcd got " + std::to_string(extra.size()) + " " +
                            extra_name + " values for " + std::to_string(points.size()) +
                            " points");
    }
  }
  if (!isFinite(viewpoint)) throw InvalidArgument(path + ": writePcd viewpoint is not finite");
  if (points.size() > std::numeric_limits<uint32_t>::max()) {
    throw InvalidArgument(path + ": writePcd: more than 2^32 - 1 points");
  }
  const Eigen::Quaterniond q(viewpoint.rotation());
  const Eigen::Vector3d t = viewpoint.translation();
  std::string out;
  out += "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n";
  out += has_extra ? "FIELDS x y z " + extra_name + "\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
                   : "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";
  out += "WIDTH " + std::to_string(points.size()) + "\nHEIGHT 1\n";
  out += "VIEWPOINT " + formatDouble(t.x()) + " " + formatDouble(t.y()) + " " +
         formatDouble(t.z()) + " " + formatDouble(q.w()) + " " + formatDouble(q.x()) + " " +
         formatDouble(q.y()) + " " + formatDouble(q.z()) + "\n";
  out += "POINTS " + std::to_string(points.size()) + "\nDATA binary\n";
  out.reserve(out.size() + points.size() * (has_extra ? 16 : 12));
  for (size_t i = 0; i < points.size(); ++i) {
    for (int a = 0; a < 3; ++a) internal::appendLe(&out, points[i][a]);
    if (has_extra) internal::appendLe(&out, extra[i]);
  }
  writeFileAtomically(path, [&](std::ostream& os) {
    os.write(out.data(), static_cast<std::streamsize>(out.size()));
  });
}

}  // namespace csqmi::io
