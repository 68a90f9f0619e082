#pragma once
/// @file Images a person can open: PNG (RGB8) written atomically, and heat maps of scalar grids.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "csqmi/core/error.hpp"

namespace csqmi::io {

/// An 8-bit RGB image, row-major, top row first.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  ///< 3 * width * height
  RgbImage() = default;
  /// Throws InvalidArgument for a negative size or one above 2^15 pixels per side.
  RgbImage(int w, int h, uint8_t fill = 255) : width(w), height(h) {
    if (w < 0 || h < 0 || w > kMaxSide || h > kMaxSide) {
      throw InvalidArgument("RgbImage: size " + std::to_string(w) + " x " + std::to_string(h) +
                            " is outside 0.." + std::to_string(kMaxSide) + " per side");
    }
    rgb.assign(3u * static_cast<size_t>(w) * static_cast<size_t>(h), fill);
  }
  /// Sets pixel (x, y), y = 0 the top row. Precondition: 0 <= x < width, 0 <= y < height.
  void set(int x, int y, uint8_t r, uint8_t g, uint8_t b) {
    uint8_t* p = &rgb[3u * (static_cast<size_t>(y) * width + x)];
    p[0] = r;
    p[1] = g;
    p[2] = b;
  }
  /// Colour of pixel (x, y). Same precondition as set().
  [[nodiscard]] std::array<uint8_t, 3> pixel(int x, int y) const {
    const uint8_t* p = &rgb[3u * (static_cast<size_t>(y) * width + x)];
    return {p[0], p[1], p[2]};
  }
  /// Largest width or height accepted (PNG allows more; a person's viewer does not).
  static constexpr int kMaxSide = 1 << 15;
};

/// Writes a PNG (8-bit RGB) atomically. Throws InvalidArgument for an empty or inconsistent image
/// and IoError when encoding or writing fails (no file is left behind then).
void writePng(const std::string& path, const RgbImage& image);

/// A colour for t in [0, 1] on a perceptually ordered map (viridis: dark purple at 0, yellow at
/// 1); t outside [0, 1] is clamped, NaN gives mid grey.
void colormap(double t, uint8_t* r, uint8_t* g, uint8_t* b);

/// Heat map of a row-major grid (`values[y * width + x]`, y = 0 is the bottom row, drawn last):
/// each cell `scale` x `scale` pixels, coloured by colormap() between the smallest and largest
/// finite value (a constant grid maps to the middle), non-finite cells grey, with a colour bar
/// (maximum at the top) to the right of the grid. Throws InvalidArgument when values.size() !=
/// width * height, a size is not positive, or the image would exceed RgbImage::kMaxSide.
[[nodiscard]] RgbImage heatmap(const std::vector<double>& values, int width, int height,
                               int scale = 4);

/// Pixels between the grid and the colour bar, and the bar's width (see heatmap()).
inline constexpr int kColorBarGap = 4;
inline constexpr int kColorBarWidth = 16;

}  // namespace csqmi::io
