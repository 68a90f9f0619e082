#pragma once
/// @file Voxel keys: integer cell indices on a regular grid.
///
/// Alignment (identical to OctoMap's, so .bt exports coincide cell for cell): along each axis,
/// cell i spans [i * res, (i + 1) * res) and its centre is (i + 0.5) * res. Keys are signed;
/// valid indices lie in [-kKeyLimit, kKeyLimit).
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>

namespace csqmi::mapping {

/// Valid cell indices are -kKeyLimit <= i < kKeyLimit on every axis (about +-104 km at 0.1 m).
inline constexpr int32_t kKeyLimit = 1 << 20;

/// Integer index of one cell.
struct VoxelKey {
  int32_t x = 0, y = 0, z = 0;

  constexpr VoxelKey() = default;
  constexpr VoxelKey(int32_t x_, int32_t y_, int32_t z_) : x(x_), y(y_), z(z_) {}
  [[nodiscard]] constexpr int32_t operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  [[nodiscard]] constexpr int32_t& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
  friend constexpr bool operator==(const VoxelKey& a, const VoxelKey& b) {
    return a.x == b.x && a.y == b.y && a.z == b.z;
  }
  friend constexpr bool operator!=(const VoxelKey& a, const VoxelKey& b) { return !(a == b); }
  friend constexpr bool operator<(const VoxelKey& a, const VoxelKey& b) {
    return a.z != b.z ? a.z < b.z : (a.y != b.y ? a.y < b.y : a.x < b.x);
  }
};

/// True when every index of `k` is inside [-kKeyLimit, kKeyLimit). Branch-free: an index i is
/// valid iff uint32(i) + kKeyLimit (mod 2^32) < 2 kKeyLimit.
[[nodiscard]] constexpr bool isValidKey(const VoxelKey& k) {
  constexpr uint32_t off = static_cast<uint32_t>(kKeyLimit), span = 2u * off;
  return ((static_cast<uint32_t>(k.x) + off) < span) & ((static_cast<uint32_t>(k.y) + off) < span) &
         ((static_cast<uint32_t>(k.z) + off) < span);
}

/// The 6 face neighbours of a cell (-x, +x, -y, +y, -z, +z). Keys at the border of the key range
/// have neighbours outside it (check isValidKey before storing).
[[nodiscard]] constexpr std::array<VoxelKey, 6> neighbors6(const VoxelKey& k) {
  return {VoxelKey(k.x - 1, k.y, k.z), VoxelKey(k.x + 1, k.y, k.z), VoxelKey(k.x, k.y - 1, k.z),
          VoxelKey(k.x, k.y + 1, k.z), VoxelKey(k.x, k.y, k.z - 1), VoxelKey(k.x, k.y, k.z + 1)};
}

/// The 26 neighbours of a cell (faces, edges and corners), z outer, then y, then x.
[[nodiscard]] inline std::array<VoxelKey, 26> neighbors26(const VoxelKey& k) {
  std::array<VoxelKey, 26> out{};
  int n = 0;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        if (dx != 0 || dy != 0 || dz != 0) out[n++] = VoxelKey(k.x + dx, k.y + dy, k.z + dz);
  return out;
}

/// Packs a valid key into 63 bits (21 per axis); a bijection on valid keys.
[[nodiscard]] constexpr uint64_t packKey(const VoxelKey& k) {
  return static_cast<uint64_t>(k.x + kKeyLimit) | (static_cast<uint64_t>(k.y + kKeyLimit) << 21) |
         (static_cast<uint64_t>(k.z + kKeyLimit) << 42);
}
[[nodiscard]] constexpr VoxelKey unpackKey(uint64_t p) {
  return {static_cast<int32_t>(p & 0x1FFFFF) - kKeyLimit,
          static_cast<int32_t>((p >> 21) & 0x1FFFFF) - kKeyLimit,
          static_cast<int32_t>((p >> 42) & 0x1FFFFF) - kKeyLimit};
}

/// Hash functor for unordered containers.
struct VoxelKeyHash {
  [[nodiscard]] size_t operator()(const VoxelKey& k) const {
    uint64_t h = packKey(k) * 0x9E3779B97F4A7C15ull;
    return static_cast<size_t>(h ^ (h >> 29));
  }
};

/// floor() for |v| < 2^62 without a libm call (the x86-64 baseline has no SSE4.1 roundsd).
[[nodiscard]] inline int64_t fastFloor(double v) {
  const int64_t i = static_cast<int64_t>(v);  // truncates toward zero
  return i - static_cast<int64_t>(v < static_cast<double>(i));
}

/// Cell index of one coordinate (floor(c / res), computed as floor(c * (1/res)) like OctoMap).
[[nodiscard]] inline int64_t coordToIndex(double c, double inv_res) {
  return fastFloor(c * inv_res);
}

/// Converts a point to its key. Returns false (and leaves `out` unspecified) when the point is not
/// finite or its cell is outside the key range.
[[nodiscard]] inline bool coordToKeyChecked(const Eigen::Vector3d& p, double inv_res,
                                            VoxelKey* out) {
  const double sx = p.x() * inv_res, sy = p.y() * inv_res, sz = p.z() * inv_res;
  constexpr double lim = static_cast<double>(kKeyLimit);
  // Written so that NaN fails every comparison and is rejected.
  if (!(sx >= -lim && sx < lim && sy >= -lim && sy < lim && sz >= -lim && sz < lim)) return false;
  *out = VoxelKey(static_cast<int32_t>(fastFloor(sx)), static_cast<int32_t>(fastFloor(sy)),
                  static_cast<int32_t>(fastFloor(sz)));
  return true;
}

/// Centre of a cell: (i + 0.5) * res on each axis.
[[nodiscard]] inline Eigen::Vector3d keyToCenter(const VoxelKey& k, double res) {
  return {(k.x + 0.5) * res, (k.y + 0.5) * res, (k.z + 0.5) * res};
}

/// Lower corner of a cell: i * res on each axis.
[[nodiscard]] inline Eigen::Vector3d keyToMinCorner(const VoxelKey& k, double res) {
  return {k.x * res, k.y * res, k.z * res};
}

}  // namespace csqmi::mapping

template <>
struct std::hash<csqmi::mapping::VoxelKey> : csqmi::mapping::VoxelKeyHash {};
