// PNG output read back with libpng's own decoder (the oracle), heat maps and top-down images.
#include <png.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>

#include "csqmi/core/error.hpp"
#include "csqmi/io/image.hpp"
#include "csqmi/io/map_export.hpp"
#include "io_test_support.hpp"

using namespace csqmi;
using namespace csqmi::io;
using namespace csqmi::io::test;

namespace {

struct Decoded {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
  [[nodiscard]] std::array<uint8_t, 3> at(int x, int y) const {
    const size_t i = 3u * (static_cast<size_t>(y) * width + x);
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

Decoded readPng(const std::string& path) {
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  REQUIRE(png_image_begin_read_from_file(&img, path.c_str()) != 0);
  img.format = PNG_FORMAT_RGB;
  Decoded d;
  d.width = static_cast<int>(img.width);
  d.height = static_cast<int>(img.height);
  d.rgb.resize(PNG_IMAGE_SIZE(img));
  REQUIRE(png_image_finish_read(&img, nullptr, d.rgb.data(), 0, nullptr) != 0);
  return d;
}

std::array<uint8_t, 3> cmap(double t) {
  std::array<uint8_t, 3> c;
  colormap(t, &c[0], &c[1], &c[2]);
  return c;
}

using Rgb = std::array<uint8_t, 3>;

}  // namespace

TEST_CASE("writePng round-trips through libpng", "[image]") {
  TempDir dir;
  RgbImage img(3, 2, 0);
  img.set(0, 0, 255, 0, 0);
  img.set(1, 0, 0, 255, 0);
  img.set(2, 0, 0, 0, 255);
  img.set(0, 1, 10, 20, 30);
  img.set(2, 1, 255, 255, 255);
  const std::string path = dir.file("a.png");
  writePng(path, img);
  const Decoded d = readPng(path);
  CHECK(d.width == 3);
  CHECK(d.height == 2);
  CHECK(d.rgb == img.rgb);
  CHECK(d.at(0, 1) == Rgb{10, 20, 30});
  CHECK(dir.entries().size() == 1);
}

TEST_CASE("writePng errors leave no file", "[image][errors]") {
  TempDir dir;
  const std::string path = dir.file("x.png");
  CSQMI_REQUIRE_THROWS_NAMING(writePng(path, RgbImage()), InvalidArgument, path,
                              "cannot write an empty image");
  RgbImage bad(2, 2);
  bad.rgb.pop_back();
  CSQMI_REQUIRE_THROWS_NAMING(writePng(path, bad), InvalidArgument, path, "image holds 11 bytes");
  const std::string no_dir = dir.file("no/dir/x.png");
  CSQMI_REQUIRE_THROWS_NAMING(writePng(no_dir, RgbImage(2, 2)), IoError, no_dir,
                              "cannot open for writing");
  CHECK(dir.entries().empty());
  REQUIRE_THROWS_AS(RgbImage(-1, 4), InvalidArgument);
}

TEST_CASE("colormap follows viridis and handles out-of-range input", "[image]") {
  // matplotlib's viridis at 0, 0.5 and 1.
  CHECK(cmap(0.0) == Rgb{68, 1, 84});
  CHECK(cmap(0.5) == Rgb{33, 144, 141});
  CHECK(cmap(1.0) == Rgb{253, 231, 37});
  CHECK(cmap(-3.0) == cmap(0.0));
  CHECK(cmap(7.0) == cmap(1.0));
  CHECK(cmap(std::nan("")) == Rgb{128, 128, 128});
  // Perceptually ordered: luminance grows monotonically.
  double last = -1.0;
  for (int i = 0; i <= 100; ++i) {
    const Rgb c = cmap(i / 100.0);
    const double lum = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    CHECK(lum >= last - 0.5);
    last = lum;
  }
}

TEST_CASE("heatmap lays out cells bottom-up with a colour bar", "[image]") {
  // 2 x 2 grid, y = 0 is the bottom row: values (x, y): (0,0)=0, (1,0)=1, (0,1)=2, (1,1)=NaN.
  const std::vector<double> v{0.0, 1.0, 2.0, std::nan("")};
  const RgbImage img = heatmap(v, 2, 2, 3);
  CHECK(img.width == 2 * 3 + kColorBarGap + kColorBarWidth);
  CHECK(img.height == 6);
  CHECK(img.pixel(0, 5) == cmap(0.0));                         // bottom-left cell
  CHECK(img.pixel(5, 3) == cmap(0.5));                         // bottom-right cell
  CHECK(img.pixel(1, 1) == cmap(1.0));                         // top-left cell
  CHECK(img.pixel(4, 0) == Rgb{160, 160, 160});                // NaN cell
  CHECK(img.pixel(6, 0) == Rgb{255, 255, 255});                // gap
  CHECK(img.pixel(2 * 3 + kColorBarGap, 0) == cmap(1.0));      // bar top = maximum
  CHECK(img.pixel(2 * 3 + kColorBarGap + 3, 5) == cmap(0.0));  // bar bottom = minimum
  // Written as PNG and decoded by libpng: same pixels.
  TempDir dir;
  writePng(dir.file("h.png"), img);
  CHECK(readPng(dir.file("h.png")).rgb == img.rgb);
  // A constant grid maps to the middle of the colour map.
  CHECK(heatmap({5.0, 5.0}, 2, 1, 1).pixel(0, 0) == cmap(0.5));
  CSQMI_REQUIRE_THROWS_NAMING((void)heatmap({1.0, 2.0}, 3, 1), InvalidArgument, "heatmap",
                              "2 values for a 3 x 1 grid");
  CSQMI_REQUIRE_THROWS_NAMING((void)heatmap({1.0}, 1, 1, 0), InvalidArgument, "heatmap",
                              "must be positive");
  CSQMI_REQUIRE_THROWS_NAMING((void)heatmap(std::vector<double>(20000, 1.0), 20000, 1, 2),
                              InvalidArgument, "heatmap", "exceeds 32768 per side");
}

TEST_CASE("writeTopDownPng colours the highest occupied cell by height", "[image][topdown]") {
  TempDir dir;
  mapping::MapConfig config;
  config.resolution_m = 0.1;
  mapping::OccupancyMap map(config);
  // Columns (x, y): (0,0) occupied at z 0; (1,0) occupied at z 0 and 4, free at 2; (2,0) free;
  // (3,1) free; (0,1), (1,1), (2,1) unknown.
  map.setLogOdds({0, 0, 0}, 1.0f);
  map.setLogOdds({1, 0, 0}, 1.0f);
  map.setLogOdds({1, 0, 4}, 1.0f);
  map.setLogOdds({1, 0, 2}, -1.0f);
  map.setLogOdds({2, 0, 3}, -1.0f);
  map.setLogOdds({3, 1, 1}, -1.0f);
  const std::string path = dir.file("top.png");
  TopDownImageOptions opt;
  opt.pixels_per_cell = 2;
  int w = 0, h = 0;
  writeTopDownPng(map, path, opt, &w, &h);
  CHECK(w == 4 * 2 + kColorBarGap + kColorBarWidth);
  CHECK(h == 2 * 2);
  const Decoded d = readPng(path);
  REQUIRE(d.width == w);
  REQUIRE(d.height == h);
  const Rgb free{kTopDownFree[0], kTopDownFree[1], kTopDownFree[2]};
  const Rgb unknown{kTopDownUnknown[0], kTopDownUnknown[1], kTopDownUnknown[2]};
  // +y is up: y = 0 is the bottom pixel row pair (rows 2-3).
  CHECK(d.at(0, 3) == cmap(0.0));  // (0,0): top cell z 0 = lowest shown
  CHECK(d.at(1, 2) == cmap(0.0));
  CHECK(d.at(2, 3) == cmap(1.0));  // (1,0): top cell z 4 = highest shown
  CHECK(d.at(4, 2) == free);       // (2,0)
  CHECK(d.at(6, 0) == free);       // (3,1)
  CHECK(d.at(0, 0) == unknown);    // (0,1)
  CHECK(d.at(3, 1) == unknown);    // (1,1)
  CHECK(d.at(8 + kColorBarGap, 0) == cmap(1.0));
  CHECK(d.at(8 + kColorBarGap, 3) == cmap(0.0));

  SECTION("automatic scale, and merging beyond max_pixels") {
    writeTopDownPng(map, path, TopDownImageOptions(), &w, &h);
    CHECK(w == 4 * 8 + kColorBarGap + kColorBarWidth);  // small maps get 8 pixels per cell
    mapping::OccupancyMap wide(config);
    for (int x = 0; x < 5000; ++x) wide.setLogOdds({x, x % 3, 0}, x < 2500 ? 1.0f : -1.0f);
    TopDownImageOptions small;
    small.max_pixels = 1000;
    writeTopDownPng(wide, path, small, &w, &h);
    CHECK(w == 1000 + kColorBarGap + kColorBarWidth);
    CHECK(h == 1);
    const Decoded m = readPng(path);
    CHECK(m.at(0, 0) == cmap(0.5));  // occupied, one height only
    CHECK(m.at(999, 0) == free);
  }
  SECTION("up_axis -y (camera convention) shows the same view as +z of the rotated map") {
    // Camera convention: y points down and z forward. The cell (x, y, z) of `map` becomes
    // (x, -z, y): its height is -y and its forward position z. The -y view must equal the
    // hand-checked +z view above, pixel for pixel.
    mapping::OccupancyMap cam(config);
    map.forEachKnown([&](const mapping::VoxelKey& k, float l) {
      cam.setLogOdds({k.x, -k.z, k.y}, l);
    });
    TopDownImageOptions up;
    up.pixels_per_cell = 2;
    up.up_axis = "-y";
    const std::string cam_path = dir.file("cam.png");
    writeTopDownPng(cam, cam_path, up, &w, &h);
    CHECK(readPng(cam_path).rgb == d.rgb);
    up.up_axis = "up";
    REQUIRE_THROWS_WITH(writeTopDownPng(cam, cam_path, up), Catch::Contains("up_axis"));
  }
  SECTION("bad options and an empty map") {
    TopDownImageOptions bad;
    bad.max_pixels = 0;
    bad.pixels_per_cell = -1;
    REQUIRE_THROWS_WITH(writeTopDownPng(map, path, bad),
                        Catch::Contains("max_pixels") && Catch::Contains("pixels_per_cell"));
    const std::string empty_path = dir.file("empty.png");
    CSQMI_REQUIRE_THROWS_NAMING(writeTopDownPng(mapping::OccupancyMap(config), empty_path),
                                InvalidArgument, empty_path, "no known cells");
    const std::string no_dir = dir.file("no/dir/top.png");
    CSQMI_REQUIRE_THROWS_NAMING(writeTopDownPng(map, no_dir), IoError, no_dir,
                                "cannot open for writing");
    CHECK(dir.entries() == std::vector<std::string>{"top.png"});
  }
}
