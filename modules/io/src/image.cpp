#include "csqmi/io/image.hpp"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <limits>

#include "csqmi/core/atomic_file.hpp"

namespace csqmi::io {

namespace {

// libpng reports errors by calling this and then longjmp-ing back to encodePng's setjmp; the
// message goes to a fixed buffer so nothing that could throw runs inside libpng.
struct PngErrorContext {
  char message[256] = {0};
};

void pngError(png_structp png, png_const_charp msg) {
  auto* ctx = static_cast<PngErrorContext*>(png_get_error_ptr(png));
  std::snprintf(ctx->message, sizeof ctx->message, "%s", msg);
  png_longjmp(png, 1);
}

void pngWarning(png_structp, png_const_charp) {}

struct PngBuffer {
  std::vector<uint8_t>* out;
  bool failed = false;
};

void pngWrite(png_structp png, png_bytep data, png_size_t n) {
  auto* buf = static_cast<PngBuffer*>(png_get_io_ptr(png));
  try {
    buf->out->insert(buf->out->end(), data, data + n);
  } catch (...) {  // never let a C++ exception cross libpng's C frames
    buf->failed = true;
    png_error(png, "out of memory while encoding");
  }
}

void pngFlush(png_structp) {}

// Encodes into memory. No object with a destructor lives between setjmp and a possible longjmp.
bool encodePng(const RgbImage& image, std::vector<uint8_t>* out, PngErrorContext* err) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, err, pngError, pngWarning);
  if (png == nullptr) {
    std::snprintf(err->message, sizeof err->message, "png_create_write_struct failed");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    std::snprintf(err->message, sizeof err->message, "png_create_info_struct failed");
    return false;
  }
  PngBuffer buf{out};
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, &buf, pngWrite, pngFlush);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width),
               static_cast<png_uint_32>(image.height), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  const size_t row_bytes = 3u * static_cast<size_t>(image.width);
  for (int y = 0; y < image.height; ++y) {
    png_write_row(png,
                  const_cast<png_bytep>(image.rgb.data() + static_cast<size_t>(y) * row_bytes));
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

struct Rgb {
  double r, g, b;
};

// Viridis (matplotlib) sampled at 9 evenly spaced points; linear in between.
constexpr Rgb kViridis[] = {{68, 1, 84},    {71, 44, 122},  {59, 81, 139},
                            {44, 113, 142}, {33, 144, 141}, {39, 173, 129},
                            {92, 200, 99},  {170, 220, 50}, {253, 231, 37}};

}  // namespace

void writePng(const std::string& path, const RgbImage& image) {
  if (image.width <= 0 || image.height <= 0) {
    throw InvalidArgument(path + ": cannot write an empty image (" + std::to_string(image.width) +
                          " x " + std::to_string(image.height) + ")");
  }
  if (image.rgb.size() != 3u * static_cast<size_t>(image.width) * image.height) {
    throw InvalidArgument(path + ": image holds " + std::to_string(image.rgb.size()) +
                          " bytes, expected 3 * " + std::to_string(image.width) + " * " +
                          std::to_string(image.height));
  }
  std::vector<uint8_t> encoded;
  PngErrorContext err;
  if (!encodePng(image, &encoded, &err)) {
    throw IoError(path + ": PNG encoding failed: " + err.message);
  }
  writeFileAtomically(path, [&](std::ostream& os) {
    os.write(reinterpret_cast<const char*>(encoded.data()),
             static_cast<std::streamsize>(encoded.size()));
  });
}

void colormap(double t, uint8_t* r, uint8_t* g, uint8_t* b) {
  if (std::isnan(t)) {
    *r = *g = *b = 128;
    return;
  }
  t = std::clamp(t, 0.0, 1.0);
  constexpr int kLast = static_cast<int>(sizeof kViridis / sizeof kViridis[0]) - 1;
  const double s = t * kLast;
  const int i = std::min(static_cast<int>(s), kLast - 1);
  const double f = s - i;
  const Rgb& a = kViridis[i];
  const Rgb& c = kViridis[i + 1];
  *r = static_cast<uint8_t>(std::lround(a.r + f * (c.r - a.r)));
  *g = static_cast<uint8_t>(std::lround(a.g + f * (c.g - a.g)));
  *b = static_cast<uint8_t>(std::lround(a.b + f * (c.b - a.b)));
}

RgbImage heatmap(const std::vector<double>& values, int width, int height, int scale) {
  if (width <= 0 || height <= 0 || scale <= 0) {
    throw InvalidArgument("heatmap: width, height and scale must be positive (got " +
                          std::to_string(width) + ", " + std::to_string(height) + ", " +
                          std::to_string(scale) + ")");
  }
  if (values.size() != static_cast<size_t>(width) * static_cast<size_t>(height)) {
    throw InvalidArgument("heatmap: " + std::to_string(values.size()) + " values for a " +
                          std::to_string(width) + " x " + std::to_string(height) + " grid");
  }
  const int64_t img_w = static_cast<int64_t>(width) * scale + kColorBarGap + kColorBarWidth;
  const int64_t img_h = static_cast<int64_t>(height) * scale;
  if (img_w > RgbImage::kMaxSide || img_h > RgbImage::kMaxSide) {
    throw InvalidArgument("heatmap: image of " + std::to_string(img_w) + " x " +
                          std::to_string(img_h) + " pixels exceeds " +
                          std::to_string(RgbImage::kMaxSide) + " per side");
  }
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (double v : values) {
    if (std::isfinite(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  const bool any = lo <= hi;
  const double span = any ? hi - lo : 0.0;
  RgbImage img(static_cast<int>(img_w), static_cast<int>(img_h), 255);
  for (int y = 0; y < height; ++y) {
    const int row = height - 1 - y;  // y = 0 is the bottom row of the picture
    for (int x = 0; x < width; ++x) {
      const double v = values[static_cast<size_t>(y) * width + x];
      uint8_t r = 160, g = 160, b = 160;
      if (std::isfinite(v)) colormap(span > 0.0 ? (v - lo) / span : 0.5, &r, &g, &b);
      for (int dy = 0; dy < scale; ++dy) {
        for (int dx = 0; dx < scale; ++dx) img.set(x * scale + dx, row * scale + dy, r, g, b);
      }
    }
  }
  const int bar_x = width * scale + kColorBarGap;
  for (int py = 0; py < img.height; ++py) {
    const double t = img.height > 1 ? 1.0 - static_cast<double>(py) / (img.height - 1) : 0.5;
    uint8_t r, g, b;
    colormap(t, &r, &g, &b);
    for (int px = 0; px < kColorBarWidth; ++px) img.set(bar_x + px, py, r, g, b);
  }
  return img;
}

}  // namespace csqmi::io
