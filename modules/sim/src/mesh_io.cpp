#include "mesh_io.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <system_error>

#include "csqmi/core/error.hpp"
#include "csqmi/internal/byte_order.hpp"
#include "csqmi/internal/text.hpp"

namespace csqmi::sim::detail {

namespace {

using internal::isBlank;
using internal::LineCursor;
using internal::parseNumber;
using internal::splitTokens;

constexpr uint64_t kMaxVertices = std::numeric_limits<uint32_t>::max();

bool finite3(const Eigen::Vector3d& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

std::string vec3(const Eigen::Vector3d& p) {
  std::ostringstream o;
  o << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return o.str();
}

// ---------------------------------------------------------------- STL

TriangleMesh parseStlImpl(std::string_view data, const std::string& path) {
  TriangleMesh m;
  const uint32_t n = data.size() >= 84 ? internal::loadLe<uint32_t>(data.data() + 80) : 0;
  if (data.size() >= 84 && data.size() == 84 + 50 * static_cast<uint64_t>(n)) {
    if (3 * static_cast<uint64_t>(n) > kMaxVertices) {
      throw ParseError(path, 0,
                       "binary STL with " + std::to_string(n) + " triangles (limit " +
                           std::to_string(kMaxVertices / 3) + ")");
    }
    m.vertices.reserve(3 * static_cast<size_t>(n));
    m.triangles.reserve(n);
    for (uint32_t t = 0; t < n; ++t) {
      const char* rec = data.data() + 84 + 50 * static_cast<size_t>(t);
      std::array<uint32_t, 3> tri{};
      for (int k = 0; k < 3; ++k) {
        const char* xyz = rec + 12 + 12 * k;  // float32 x, y, z, little-endian
        const Eigen::Vector3d p(internal::loadLe<float>(xyz), internal::loadLe<float>(xyz + 4),
                                internal::loadLe<float>(xyz + 8));
        if (!finite3(p)) {
          throw ParseError(path, 0,
                           "binary STL triangle " + std::to_string(t) + " (byte offset " +
                               std::to_string(84 + 50 * static_cast<uint64_t>(t)) +
                               ") has a non-finite vertex " + vec3(p));
        }
        tri[k] = static_cast<uint32_t>(m.vertices.size());
        m.vertices.push_back(p);
      }
      m.triangles.push_back(tri);
    }
    return m;
  }
  size_t first = 0;
  while (first < data.size() && (isBlank(data[first]) || data[first] == '\n')) ++first;
  if (data.compare(first, 5, "solid") != 0) {
    throw ParseError(path, 1,
                     "neither a binary STL (size " + std::to_string(data.size()) +
                         " bytes, not 84 + 50 x triangles) nor an ASCII one ('solid')");
  }
  LineCursor lines(data, 0, 0);
  std::string_view line;
  std::vector<std::string_view> tok;
  std::vector<uint32_t> facet;
  while (lines.next(&line)) {
    splitTokens(line, &tok);
    if (tok.empty()) continue;
    const int line_no = lines.lineNumber();
    if (tok[0] == "vertex") {
      Eigen::Vector3d p;
      bool oor = false;
      if (tok.size() != 4 || !parseNumber(tok[1], &p.x(), &oor) ||
          !parseNumber(tok[2], &p.y(), &oor) || !parseNumber(tok[3], &p.z(), &oor)) {
        throw ParseError(path, line_no,
                         oor ? "a vertex coordinate does not fit a float64"
                             : "a vertex needs three numbers, got " + internal::quoted(line));
      }
      if (!finite3(p)) throw ParseError(path, line_no, "non-finite vertex " + vec3(p));
      if (facet.size() >= 3) {
        throw ParseError(path, line_no, "a facet has more than 3 vertices");
      }
      facet.push_back(static_cast<uint32_t>(m.vertices.size()));
      m.vertices.push_back(p);
    } else if (tok[0] == "endfacet") {
      if (facet.size() != 3) {
        throw ParseError(path, line_no,
                         "a facet has " + std::to_string(facet.size()) + " vertices, not 3");
      }
      m.triangles.push_back({facet[0], facet[1], facet[2]});
      facet.clear();
    }
    if (m.vertices.size() >= kMaxVertices) throw ParseError(path, line_no, "too many vertices");
  }
  if (!facet.empty()) {
    throw ParseError(path, lines.lineNumber(),
                     "the file ends inside a facet (truncated? no 'endfacet')");
  }
  return m;
}

// ---------------------------------------------------------------- PLY

enum class Scalar : uint8_t { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

bool scalarOf(std::string_view s, Scalar* t) {
  static const struct {
    const char* name;
    Scalar type;
  } kNames[] = {
      {"char", Scalar::kInt8},      {"int8", Scalar::kInt8},       {"uchar", Scalar::kUint8},
      {"uint8", Scalar::kUint8},    {"short", Scalar::kInt16},     {"int16", Scalar::kInt16},
      {"ushort", Scalar::kUint16},  {"uint16", Scalar::kUint16},   {"int", Scalar::kInt32},
      {"int32", Scalar::kInt32},    {"uint", Scalar::kUint32},     {"uint32", Scalar::kUint32},
      {"float", Scalar::kFloat32},  {"float32", Scalar::kFloat32}, {"double", Scalar::kFloat64},
      {"float64", Scalar::kFloat64}};
  for (const auto& n : kNames)
    if (s == n.name) {
      *t = n.type;
      return true;
    }
  return false;
}

const char* nameOf(Scalar t) {
  static const char* kNames[] = {"int8",  "uint8",  "int16",   "uint16",
                                 "int32", "uint32", "float32", "float64"};
  return kNames[static_cast<int>(t)];
}

size_t sizeOf(Scalar t) {
  static const size_t kSizes[] = {1, 1, 2, 2, 4, 4, 4, 8};
  return kSizes[static_cast<int>(t)];
}

bool isInteger(Scalar t) { return t != Scalar::kFloat32 && t != Scalar::kFloat64; }

struct PlyProperty {
  std::string name;
  bool is_list = false;
  Scalar type = Scalar::kFloat32;  // the value type (a list's item type)
  Scalar count = Scalar::kUint8;   // a list's count type
  int role = -1;                   // vertex: 0, 1, 2 = x, y, z; face: 3 = the index list
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  int line = 0;
  std::vector<PlyProperty> props;
};

enum class PlyFormat { kAscii, kBinaryLittle, kBinaryBig };

struct PlyHeader {
  PlyFormat format = PlyFormat::kAscii;
  std::vector<PlyElement> elements;
  size_t data_offset = 0;
  int lines = 0;               // header lines, end_header included
  int vertex = -1, face = -1;  // element indices
};

PlyHeader parsePlyHeader(std::string_view data, const std::string& path) {
  PlyHeader h;
  LineCursor lines(data, 0, 0);
  std::string_view line;
  std::vector<std::string_view> tok;
  if (data.empty()) throw ParseError(path, 0, "empty file (not a PLY file)");
  const bool has_line = lines.next(&line);
  if (has_line) splitTokens(line, &tok);
  if (!has_line || tok.size() != 1 || tok[0] != "ply") {
    throw ParseError(path, 1,
                     "not a PLY file: the first line is " + internal::quoted(line) + ", not 'ply'");
  }
  bool have_format = false, ended = false;
  while (!ended && lines.next(&line)) {
    const int ln = lines.lineNumber();
    splitTokens(line, &tok);
    if (tok.empty()) continue;
    const std::string_view kw = tok[0];
    if (kw == "comment" || kw == "obj_info") continue;
    if (kw == "format") {
      if (have_format) throw ParseError(path, ln, "a second 'format' line");
      if (tok.size() != 3) {
        throw ParseError(path, ln,
                         "'format' expects a format and a version, got " + internal::quoted(line));
      }
      if (tok[1] == "ascii") {
        h.format = PlyFormat::kAscii;
      } else if (tok[1] == "binary_little_endian") {
        h.format = PlyFormat::kBinaryLittle;
      } else if (tok[1] == "binary_big_endian") {
        h.format = PlyFormat::kBinaryBig;
      } else {
        throw ParseError(path, ln,
                         "unknown PLY format " + internal::quoted(tok[1]) +
                             " (ascii, binary_little_endian or binary_big_endian)");
      }
      if (tok[2] != "1.0") {
        throw ParseError(path, ln,
                         "unsupported PLY version " + internal::quoted(tok[2]) + " (1.0)");
      }
      have_format = true;
    } else if (kw == "element") {
      PlyElement e;
      if (tok.size() != 3) {
        throw ParseError(path, ln,
                         "'element' expects a name and a count, got " + internal::quoted(line));
      }
      e.name = std::string(tok[1]);
      if (tok[2].front() == '+' || !parseNumber(tok[2], &e.count)) {
        throw ParseError(
            path, ln,
            "element count " + internal::quoted(tok[2]) + " is not a non-negative integer");
      }
      e.line = ln;
      for (const PlyElement& o : h.elements)
        if (o.name == e.name) {
          throw ParseError(path, ln, "element " + internal::quoted(e.name) + " declared twice");
        }
      h.elements.push_back(std::move(e));
    } else if (kw == "property") {
      if (h.elements.empty()) throw ParseError(path, ln, "a property before any element");
      PlyElement& e = h.elements.back();
      PlyProperty p;
      if (tok.size() >= 2 && tok[1] == "list") {
        if (tok.size() != 5) {
          throw ParseError(path, ln,
                           "'property list' expects a count type, an item type and a name, got " +
                               internal::quoted(line));
        }
        p.is_list = true;
        if (!scalarOf(tok[2], &p.count) || !scalarOf(tok[3], &p.type)) {
          throw ParseError(path, ln,
                           "unknown property type " +
                               internal::quoted(scalarOf(tok[2], &p.count) ? tok[3] : tok[2]));
        }
        if (!isInteger(p.count)) {
          throw ParseError(
              path, ln, "list count type " + internal::quoted(tok[2]) + " is not an integer type");
        }
        p.name = std::string(tok[4]);
      } else {
        if (tok.size() != 3) {
          throw ParseError(path, ln,
                           "'property' expects a type and a name, got " + internal::quoted(line));
        }
        if (!scalarOf(tok[1], &p.type)) {
          throw ParseError(path, ln, "unknown property type " + internal::quoted(tok[1]));
        }
        p.name = std::string(tok[2]);
      }
      for (const PlyProperty& o : e.props)
        if (o.name == p.name) {
          throw ParseError(path, ln,
                           "property " + internal::quoted(p.name) + " appears twice in element " +
                               internal::quoted(e.name));
        }
      e.props.push_back(std::move(p));
    } else if (kw == "end_header") {
      ended = true;
    } else {
      throw ParseError(path, ln, "unknown PLY header keyword " + internal::quoted(kw));
    }
  }
  if (!ended) {
    throw ParseError(path, lines.lineNumber(), "no 'end_header' line (truncated header?)");
  }
  if (!have_format) throw ParseError(path, lines.lineNumber(), "no 'format' line in the header");
  h.lines = lines.lineNumber();
  h.data_offset = lines.position();

  // Roles: the vertex element's x, y, z, the face element's index list.
  for (size_t i = 0; i < h.elements.size(); ++i) {
    PlyElement& e = h.elements[i];
    if (e.count > 0 && e.props.empty()) {
      throw ParseError(path, e.line,
                       "element " + internal::quoted(e.name) + " declares no property");
    }
    if (e.name == "vertex") {
      h.vertex = static_cast<int>(i);
      for (int a = 0; a < 3; ++a) {
        const char* axis = a == 0 ? "x" : (a == 1 ? "y" : "z");
        auto it = std::find_if(e.props.begin(), e.props.end(),
                               [&](const PlyProperty& p) { return p.name == axis; });
        if (it == e.props.end()) {
          throw ParseError(path, e.line,
                           std::string("element 'vertex' has no property '") + axis + "'");
        }
        if (it->is_list) {
          throw ParseError(
              path, e.line,
              std::string("property '") + axis + "' of element 'vertex' is a list, not a scalar");
        }
        it->role = a;
      }
      if (e.count > kMaxVertices) {
        throw ParseError(path, e.line,
                         "element 'vertex' declares " + std::to_string(e.count) +
                             " vertices (limit " + std::to_string(kMaxVertices) + ")");
      }
    } else if (e.name == "face") {
      h.face = static_cast<int>(i);
      auto it = std::find_if(e.props.begin(), e.props.end(),
                             [](const PlyProperty& p) { return p.name == "vertex_indices"; });
      if (it == e.props.end()) {
        it = std::find_if(e.props.begin(), e.props.end(),
                          [](const PlyProperty& p) { return p.name == "vertex_index"; });
      }
      if (it == e.props.end()) {
        throw ParseError(path, e.line,
                         "element 'face' has no list property 'vertex_indices' or "
                         "'vertex_index'");
      }
      if (!it->is_list) {
        throw ParseError(path, e.line,
                         "property " + internal::quoted(it->name) +
                             " of element 'face' is a scalar, not a "
                             "list");
      }
      if (!isInteger(it->type)) {
        throw ParseError(path, e.line,
                         "property " + internal::quoted(it->name) + " of element 'face' holds " +
                             nameOf(it->type) + " values, not integer indices");
      }
      it->role = 3;
    }
  }
  if (h.vertex < 0) throw ParseError(path, h.lines, "the PLY file has no 'vertex' element");

  // Absurd counts: every element needs at least a minimum number of bytes (binary: its scalars
  // and list counts; ascii: one character and one separator per value), so the counts cannot
  // exceed what the bytes after the header can hold. Checked before anything is allocated.
  const uint64_t remaining = data.size() - h.data_offset;
  // (ascii: the last line may lack its newline).
  uint64_t budget = remaining + (h.format == PlyFormat::kAscii ? 1 : 0);
  for (const PlyElement& e : h.elements) {
    uint64_t min_bytes = 0;
    for (const PlyProperty& p : e.props) {
      min_bytes += h.format == PlyFormat::kAscii ? 2 : sizeOf(p.is_list ? p.count : p.type);
    }
    if (e.count == 0) continue;
    if (e.count > budget / min_bytes) {
      throw ParseError(path, e.line,
                       "element " + internal::quoted(e.name) + " declares " +
                           std::to_string(e.count) + " entries of at least " +
                           std::to_string(min_bytes) + " bytes each, but only " +
                           std::to_string(remaining) +
                           " bytes follow the header (truncated file or absurd count)");
    }
    budget -= e.count * min_bytes;
  }
  return h;
}

/// Reads PLY values: ascii tokens of a line, or binary bytes with the file's byte order.
class PlyValueReader {
 public:
  PlyValueReader(std::string_view data, const PlyHeader& h, const std::string& path)
      : data_(data),
        h_(h),
        path_(path),
        pos_(h.data_offset),
        lines_(data, h.data_offset, h.lines) {}

  /// Starts entry `index` of element `e` (ascii: its line).
  void beginEntry(const PlyElement& e, uint64_t index) {
    e_ = &e;
    index_ = index;
    if (h_.format != PlyFormat::kAscii) return;
    std::string_view line;
    do {
      if (!lines_.next(&line)) {
        throw ParseError(path_, lines_.lineNumber(),
                         "the file ends at entry " + std::to_string(index) + " of the " +
                             std::to_string(e.count) + " of element " + internal::quoted(e.name) +
                             " (truncated)");
      }
      splitTokens(line, &tok_);
    } while (tok_.empty());
    next_tok_ = 0;
  }
  /// Ends the entry (ascii: no value may be left on the line).
  void endEntry() {
    if (h_.format != PlyFormat::kAscii || next_tok_ == tok_.size()) return;
    fail("entry " + std::to_string(index_) + " of element " + internal::quoted(e_->name) + " has " +
         std::to_string(tok_.size()) + " values, more than its properties take (" +
         std::to_string(next_tok_) + ")");
  }
  /// After the last element: ascii data must be over.
  void finish() {
    if (h_.format != PlyFormat::kAscii) return;
    std::string_view line;
    while (lines_.next(&line)) {
      splitTokens(line, &tok_);
      if (!tok_.empty()) {
        fail("data after the last element the header declares (counts too small?)");
      }
    }
  }

  /// A floating-point or integer value as double (x, y, z).
  double readDouble(Scalar t, const std::string& what) {
    if (h_.format == PlyFormat::kAscii) {
      const std::string_view s = token(what);
      bool oor = false;
      if (t == Scalar::kFloat32) {
        float f;
        if (!parseNumber(s, &f, &oor)) badNumber(s, t, what, oor);
        return f;
      }
      if (t == Scalar::kFloat64) {
        double d;
        if (!parseNumber(s, &d, &oor)) badNumber(s, t, what, oor);
        return d;
      }
      return static_cast<double>(asciiInteger(s, t, what));
    }
    if (t == Scalar::kFloat32) return binary<float>(what);
    if (t == Scalar::kFloat64) return binary<double>(what);
    return static_cast<double>(binaryInteger(t, what));
  }
  /// An integer value (list counts, indices).
  int64_t readInteger(Scalar t, const std::string& what) {
    if (h_.format == PlyFormat::kAscii) return asciiInteger(token(what), t, what);
    return binaryInteger(t, what);
  }
  /// Skips one value of any type (ascii: still checked to be a number of that type).
  void skip(Scalar t, const std::string& what) {
    if (h_.format == PlyFormat::kAscii) {
      (void)readDouble(t, what);
      return;
    }
    need(sizeOf(t), what);
    pos_ += sizeOf(t);
  }
  /// Skips `n` values of type `t` (binary: checked against the remaining bytes first).
  void skipMany(Scalar t, uint64_t n, const std::string& what) {
    if (h_.format == PlyFormat::kAscii) {
      for (uint64_t i = 0; i < n; ++i) (void)readDouble(t, what);
      return;
    }
    if (n > (data_.size() - pos_) / sizeOf(t)) {
      truncated(n * sizeOf(t), what);
    }
    pos_ += n * sizeOf(t);
  }
  [[noreturn]] void fail(const std::string& problem) const {
    throw ParseError(path_, h_.format == PlyFormat::kAscii ? lines_.lineNumber() : 0,
                     problem + where());
  }

 private:
  std::string where() const {
    if (h_.format == PlyFormat::kAscii) return "";
    return " (byte offset " + std::to_string(pos_) + ")";
  }
  std::string_view token(const std::string& what) {
    if (next_tok_ >= tok_.size()) {
      fail("entry " + std::to_string(index_) + " of element " + internal::quoted(e_->name) +
           " has " + std::to_string(tok_.size()) + " values, too few for its properties (missing " +
           what + ")");
    }
    return tok_[next_tok_++];
  }
  [[noreturn]] void badNumber(std::string_view s, Scalar t, const std::string& what, bool oor) {
    fail(what + " of entry " + std::to_string(index_) + " of element " +
         internal::quoted(e_->name) + ": " + internal::quoted(s) +
         (oor ? " does not fit a " : " is not a valid ") + nameOf(t));
  }
  int64_t asciiInteger(std::string_view s, Scalar t, const std::string& what) {
    int64_t v = 0;
    bool oor = false;
    if (!isInteger(t)) {
      // A float-typed value read as an integer never happens (types are checked in the header).
      badNumber(s, t, what, false);
    }
    if (!parseNumber(s, &v, &oor)) badNumber(s, t, what, oor);
    int64_t lo = 0, hi = 0;
    switch (t) {
      case Scalar::kInt8:
        lo = INT8_MIN, hi = INT8_MAX;
        break;
      case Scalar::kUint8:
        lo = 0, hi = UINT8_MAX;
        break;
      case Scalar::kInt16:
        lo = INT16_MIN, hi = INT16_MAX;
        break;
      case Scalar::kUint16:
        lo = 0, hi = UINT16_MAX;
        break;
      case Scalar::kInt32:
        lo = INT32_MIN, hi = INT32_MAX;
        break;
      default:
        lo = 0, hi = UINT32_MAX;
        break;
    }
    if (v < lo || v > hi) badNumber(s, t, what, true);
    return v;
  }
  void truncated(uint64_t bytes, const std::string& what) const {
    fail("truncated data: " + what + " of entry " + std::to_string(index_) + " of element " +
         internal::quoted(e_->name) + " needs " + std::to_string(bytes) + " bytes, " +
         std::to_string(data_.size() - pos_) + " left in the file");
  }
  void need(size_t n, const std::string& what) const {
    if (data_.size() - pos_ < n) truncated(n, what);
  }
  /// The next binary value of type T, in the file's byte order.
  template <class T>
  T binary(const std::string& what) {
    need(sizeof(T), what);
    const char* p = data_.data() + pos_;
    pos_ += sizeof(T);
    return h_.format == PlyFormat::kBinaryBig ? internal::loadBe<T>(p) : internal::loadLe<T>(p);
  }
  template <class T>
  int64_t binaryAsInteger(const std::string& what) {
    return binary<T>(what);
  }
  int64_t binaryInteger(Scalar t, const std::string& what) {
    if (!isInteger(t)) fail(what + ": " + nameOf(t) + " is not an integer type");
    // Indexed by Scalar (its integer types come first, in this order).
    using Read = int64_t (PlyValueReader::*)(const std::string&);
    static constexpr Read kRead[] = {
        &PlyValueReader::binaryAsInteger<int8_t>,  &PlyValueReader::binaryAsInteger<uint8_t>,
        &PlyValueReader::binaryAsInteger<int16_t>, &PlyValueReader::binaryAsInteger<uint16_t>,
        &PlyValueReader::binaryAsInteger<int32_t>, &PlyValueReader::binaryAsInteger<uint32_t>};
    return (this->*kRead[static_cast<int>(t)])(what);
  }

  std::string_view data_;
  const PlyHeader& h_;
  const std::string& path_;
  size_t pos_;
  LineCursor lines_;
  std::vector<std::string_view> tok_;
  size_t next_tok_ = 0;
  const PlyElement* e_ = nullptr;
  uint64_t index_ = 0;
};

TriangleMesh parsePlyImpl(std::string_view data, const std::string& path) {
  const PlyHeader h = parsePlyHeader(data, path);
  TriangleMesh m;
  const uint64_t num_vertices = h.elements[static_cast<size_t>(h.vertex)].count;
  // Bounded by the size check (at most 8 bytes reserved per byte of the file); the triangles are
  // not reserved from the face count (a face may take a single byte and make no triangle).
  m.vertices.reserve(num_vertices);
  PlyValueReader r(data, h, path);
  for (size_t ei = 0; ei < h.elements.size(); ++ei) {
    const PlyElement& e = h.elements[ei];
    const bool is_vertex = static_cast<int>(ei) == h.vertex;
    for (uint64_t n = 0; n < e.count; ++n) {
      r.beginEntry(e, n);
      Eigen::Vector3d p(0, 0, 0);
      for (const PlyProperty& prop : e.props) {
        const std::string what = "property " + internal::quoted(prop.name);
        if (prop.role >= 0 && prop.role < 3) {
          p[prop.role] = r.readDouble(prop.type, what);
        } else if (!prop.is_list) {
          r.skip(prop.type, what);
        } else {
          const int64_t count = r.readInteger(prop.count, what + " (list count)");
          if (count < 0) {
            r.fail("negative list count " + std::to_string(count) + " in " + what + " of entry " +
                   std::to_string(n) + " of element " + internal::quoted(e.name));
          }
          if (prop.role != 3) {
            r.skipMany(prop.type, static_cast<uint64_t>(count), what);
            continue;
          }
          if (count < 3) {  // a point or a line: no surface
            r.skipMany(prop.type, static_cast<uint64_t>(count), what);
            continue;
          }
          // Fan (v0, vi, vi+1), indices checked against the declared vertex count.
          uint32_t first = 0, prev = 0;
          for (int64_t k = 0; k < count; ++k) {
            const int64_t idx = r.readInteger(prop.type, what);
            if (idx < 0 || static_cast<uint64_t>(idx) >= num_vertices) {
              r.fail("face " + std::to_string(n) + ": vertex index " + std::to_string(idx) +
                     " out of range (" + std::to_string(num_vertices) + " vertices)");
            }
            const uint32_t v = static_cast<uint32_t>(idx);
            if (k == 0) {
              first = v;
            } else if (k >= 2) {
              m.triangles.push_back({first, prev, v});
            }
            prev = v;
          }
        }
      }
      r.endEntry();
      if (is_vertex) {
        if (!finite3(p)) r.fail("vertex " + std::to_string(n) + " is not finite " + vec3(p));
        m.vertices.push_back(p);
      }
    }
  }
  r.finish();
  return m;
}

// ---------------------------------------------------------------- OBJ

TriangleMesh parseObjImpl(std::string_view data, const std::string& path) {
  TriangleMesh m;
  LineCursor lines(data, 0, 0);
  std::string_view line;
  std::vector<std::string_view> tok;
  uint64_t max_forward = 0;  // largest 1-based index beyond the vertices defined so far
  int max_forward_line = 0;
  size_t statements = 0;
  while (lines.next(&line)) {
    const int ln = lines.lineNumber();
    for (const char c : line) {
      const unsigned char u = static_cast<unsigned char>(c);
      if (u < 0x20 && !isBlank(c)) {
        throw ParseError(path, ln,
                         "binary byte " + internal::quoted(std::string_view(&c, 1)) +
                             " in the line (not a text OBJ file)");
      }
    }
    const size_t hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    splitTokens(line, &tok);
    if (tok.empty()) continue;
    if (tok[0] == "v") {
      ++statements;
      if (tok.size() < 4 || tok.size() > 8) {
        throw ParseError(path, ln,
                         "'v' expects x y z [w] (3 or 4 numbers, or x y z r g b), got " +
                             std::to_string(tok.size() - 1));
      }
      Eigen::Vector3d p;
      for (size_t i = 1; i < tok.size(); ++i) {
        double d;
        bool oor = false;
        if (!parseNumber(tok[i], &d, &oor)) {
          throw ParseError(path, ln,
                           "vertex value " + internal::quoted(tok[i]) +
                               (oor ? " does not fit a float64" : " is not a number"));
        }
        if (i <= 3) p[static_cast<int>(i - 1)] = d;
      }
      if (!finite3(p)) {
        throw ParseError(
            path, ln,
            "vertex " + std::to_string(m.vertices.size() + 1) + " is not finite " + vec3(p));
      }
      if (m.vertices.size() >= kMaxVertices) throw ParseError(path, ln, "too many vertices");
      m.vertices.push_back(p);
    } else if (tok[0] == "f") {
      ++statements;
      if (tok.size() < 4) {
        throw ParseError(path, ln,
                         "a face needs at least 3 vertices, got " + std::to_string(tok.size() - 1));
      }
      uint32_t first = 0, prev = 0;
      for (size_t i = 1; i < tok.size(); ++i) {
        // i, i/j, i//k, i/j/k: the vertex index is the first part; the others must be integers.
        const std::string_view t = tok[i];
        std::string_view parts[3];
        const size_t np = static_cast<size_t>(std::count(t.begin(), t.end(), '/')) + 1;
        bool ok = np <= 3;
        if (ok) {
          size_t b = 0;
          for (size_t k = 0; k < np; ++k) {
            const size_t e = k + 1 < np ? t.find('/', b) : t.size();
            parts[k] = t.substr(b, e - b);
            b = e + 1;
          }
        }
        int64_t idx = 0, other = 0;
        ok = ok && parseNumber(parts[0], &idx) && idx != 0;
        // i/j: j required; i//k: j empty, k required; i/j/k.
        if (ok && np == 2) ok = parseNumber(parts[1], &other);
        if (ok && np == 3) {
          ok = (parts[1].empty() || parseNumber(parts[1], &other)) && parseNumber(parts[2], &other);
        }
        if (!ok) {
          throw ParseError(path, ln,
                           "face vertex " + internal::quoted(t) +
                               " is not i, i/j, i//k or i/j/k with non-zero integers");
        }
        uint64_t v;
        if (idx > 0) {
          v = static_cast<uint64_t>(idx - 1);
          if (v >= m.vertices.size() && v >= max_forward) {
            max_forward = v + 1;
            max_forward_line = ln;
          }
          if (v >= kMaxVertices) {
            throw ParseError(path, ln, "vertex index " + std::to_string(idx) + " out of range");
          }
        } else {
          // Relative: -1 is the last vertex defined so far.
          if (static_cast<uint64_t>(-(idx + 1)) >= m.vertices.size()) {
            throw ParseError(path, ln,
                             "relative vertex index " + std::to_string(idx) +
                                 " reaches before the first vertex (" +
                                 std::to_string(m.vertices.size()) + " defined so far)");
          }
          v = m.vertices.size() + static_cast<uint64_t>(idx);
        }
        const uint32_t vi = static_cast<uint32_t>(v);
        if (i == 1) {
          first = vi;
        } else if (i >= 3) {
          m.triangles.push_back({first, prev, vi});
        }
        prev = vi;
      }
    }
    // Every other statement (vt, vn, vp, g, o, s, usemtl, mtllib, l, p, ...) is ignored.
  }
  if (max_forward > m.vertices.size()) {
    throw ParseError(path, max_forward_line,
                     "vertex index " + std::to_string(max_forward) + " out of range (" +
                         std::to_string(m.vertices.size()) + " vertices in the file)");
  }
  if (statements == 0) {
    throw ParseError(path, 0, "no 'v' or 'f' statement (empty, or not an OBJ file)");
  }
  return m;
}

std::string readBytes(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw IoError(path + ": cannot read the mesh: is a directory");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open the mesh (" + std::strerror(errno) + ")");
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) throw IoError(path + ": read error");
  return std::move(buf).str();
}

}  // namespace

std::string lowerExtension(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  const size_t slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return internal::toLowerAscii(std::string_view(path).substr(dot));
}

TriangleMesh parseStl(std::string_view bytes, const std::string& name) {
  return parseStlImpl(bytes, name);
}

TriangleMesh parsePly(std::string_view bytes, const std::string& name) {
  return parsePlyImpl(bytes, name);
}

TriangleMesh parseObj(std::string_view bytes, const std::string& name) {
  return parseObjImpl(bytes, name);
}

TriangleMesh readMeshFile(const std::string& path) {
  const std::string ext = lowerExtension(path);
  if (ext != ".stl" && ext != ".ply" && ext != ".obj") {
    throw InvalidArgument(path + ": unknown mesh extension '" + ext + "' (use .stl, .ply or .obj)");
  }
  const std::string data = readBytes(path);
  if (ext == ".stl") return parseStl(data, path);
  if (ext == ".ply") return parsePly(data, path);
  return parseObj(data, path);
}

}  // namespace csqmi::sim::detail
