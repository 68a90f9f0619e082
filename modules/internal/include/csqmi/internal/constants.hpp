#pragma once
/// @file Mathematical constants shared by the csqmi modules (internal: not installed, not part of
/// the public API). M_PI is not standard C++17; this is the one definition the sources use.

// Hidden: linked into several shared modules, these symbols must not be exported by any of them.
#pragma GCC visibility push(hidden)

namespace csqmi::internal {

/// pi to more digits than a double holds (the same double as glibc's M_PI).
inline constexpr double kPi = 3.14159265358979323846;
/// Degrees to radians: multiply a value in degrees by this.
inline constexpr double kDegToRad = kPi / 180.0;

}  // namespace csqmi::internal

#pragma GCC visibility pop
