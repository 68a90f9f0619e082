#pragma once
/// @file Readers of the triangle-mesh world formats: STL (binary, ASCII), PLY (ascii,
/// binary_little_endian, binary_big_endian) and Wavefront OBJ. Private to csqmi::sim.
///
/// Ours rather than PCL's (pcl::io::loadPLYFile / loadOBJFile): those live in libpcl_io, which
/// pulls 29 VTK libraries, OpenNI2 and more into every process linking csqmi::sim (82 shared
/// libraries for the csqmi executable, ~0.035 s of system time per start, issue 9), and they
/// print rather than report most parse errors. Every problem here is a csqmi::ParseError naming
/// the file, the line (text formats; 0 for binary data, whose messages give the byte offset) and
/// what is wrong; no input can make a reader crash, read out of bounds or allocate more than a
/// small multiple of the file's size (element counts are checked against the bytes that follow
/// the header before anything is allocated).
///
/// Supported subset (the same text is in docs/sim.md):
///  - PLY: the `vertex` element's scalar x, y, z of any PLY scalar type (char, uchar, short,
///    ushort, int, uint, float, double, or int8 ... float64), the `face` element's list property
///    `vertex_indices` (or `vertex_index`) with any integer count and index type; polygons are
///    fanned into triangles (v0, vi, vi+1), faces with fewer than 3 indices are skipped. Every
///    other property (scalar or list) and every other element is read past and ignored; comment
///    and obj_info lines are ignored. ASCII data is one element per line (blank lines skipped);
///    a line with too few or too many values, or data after the last declared element, is an
///    error. Trailing bytes after binary data are ignored.
///  - OBJ: `v x y z [w]` (w ignored; also the common `v x y z r g b` colour extension), `f` with
///    vertex references i, i/j, i//k or i/j/k, 1-based or negative (relative to the vertices
///    defined so far), polygons fanned; `#` comments; every other statement (vt, vn, g, o, s,
///    usemtl, mtllib, l, p, ...) ignored. Positive indices may refer forward (checked against the
///    final vertex count).
///  - STL: binary (80-byte header, uint32 count, 50 bytes per triangle; recognised by its exact
///    size even when the header starts with "solid") or ASCII ("vertex x y z", three per facet).
///  - All: every vertex must be finite (NaN / inf is an error, as is a text number too large for
///    its type); every face index must name an existing vertex.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace csqmi::sim::detail {

/// A triangle soup: vertices and index triples into them (every index < vertices.size()).
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<uint32_t, 3>> triangles;
};

/// Parses the bytes of an STL / PLY / OBJ file; `name` is the file named in errors.
/// Throws ParseError (see the file comment for what is checked).
[[nodiscard]] TriangleMesh parseStl(std::string_view bytes, const std::string& name);
[[nodiscard]] TriangleMesh parsePly(std::string_view bytes, const std::string& name);
[[nodiscard]] TriangleMesh parseObj(std::string_view bytes, const std::string& name);

/// Reads `path` and parses it by its extension (.stl, .ply, .obj, any case). Throws IoError when
/// the file cannot be opened or read (missing, a directory), InvalidArgument for another
/// extension, ParseError for malformed content.
[[nodiscard]] TriangleMesh readMeshFile(const std::string& path);

/// The extension of `path` with its dot, lower case ("" when the file name has none).
[[nodiscard]] std::string lowerExtension(const std::string& path);

}  // namespace csqmi::sim::detail
