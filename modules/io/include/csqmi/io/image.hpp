#pragma once
/// @file Images a person can open: PNG (RGB8) written atomically, and heat maps of scalar grids.
#include <cstdint>
#include <string>
#include <vector>

namespace csqmi::io {

/// An 8-bit RGB image, row-major, top row first.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  ///< 3 * width * height
  RgbImage() = default;
  RgbImage(int w, int h, uint8_t fill = 255) : width(w), height(h), rgb(3u * w * h, fill) {}
  void set(int x, int y, uint8_t r, uint8_t g, uint8_t b) {
    uint8_t* p = &rgb[3u * (static_cast<size_t>(y) * width + x)];
    p[0] = r; p[1] = g; p[2] = b;
  }
};

/// Writes a PNG atomically. Throws IoError.
void writePng(const std::string& path, const RgbImage& image);

/// A colour for t in [0, 1] on a perceptually ordered map (viridis-like).
void colormap(double t, uint8_t* r, uint8_t* g, uint8_t* b);

/// Heat map of a row-major grid (`values[y * width + x]`, y = 0 is the bottom row, shown last):
/// NaN cells drawn grey, each cell `scale` pixels, with a colour bar on the right.
[[nodiscard]] RgbImage heatmap(const std::vector<double>& values, int width, int height,
                               int scale = 4);

}  // namespace csqmi::io
