// PNG output read back with libpng's own decoder (the oracle), heat maps and top-down images.
#include <png.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <random>
#include <utility>
#include <vector>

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

TEST_CASE("rasterizeTopDown: hand-worked columns, a height band, merging and up axes",
          "[image][topdown]") {
  mapping::MapConfig config;
  config.resolution_m = 0.1;
  mapping::OccupancyMap map(config);
  // Columns (x, y) from x = 2, y = -1: (2,-1) occupied at z 0 and 4, free at 2; (3,-1) free at
  // z 3; (4,0) free at z 1; (2,0), (3,0) unknown; (4,-1) occupied at z -2.
  map.setLogOdds({2, -1, 0}, 1.0f);
  map.setLogOdds({2, -1, 4}, 1.0f);
  map.setLogOdds({2, -1, 2}, -1.0f);
  map.setLogOdds({3, -1, 3}, -1.0f);
  map.setLogOdds({4, 0, 1}, -1.0f);
  map.setLogOdds({4, -1, -2}, 1.0f);
  using CS = ColumnState;
  constexpr int32_t kNo = TopDownRaster::kNoTop;
  const TopDownRaster r = rasterizeTopDown(map);
  CHECK(r.width == 3);
  CHECK(r.height == 2);
  CHECK(r.merge == 1);
  CHECK(r.u_min == 2);
  CHECK(r.v_min == -1);
  CHECK(r.state == std::vector<CS>{CS::kOccupied, CS::kFree, CS::kOccupied,  // y = -1
                                   CS::kUnknown, CS::kUnknown, CS::kFree});  // y = 0
  CHECK(r.top == std::vector<int32_t>{4, kNo, -2, kNo, kNo, kNo});
  CHECK(r.index(2, 1) == 5);

  // Band z in [0.1, 0.35] m = keys 1..3: (2,-1) keeps only its free cell at 2, (4,-1) drops out;
  // the columns still span the whole map.
  TopDownRasterOptions band;
  band.band_min_m = 0.1;
  band.band_max_m = 0.35;
  const TopDownRaster b = rasterizeTopDown(map, band);
  CHECK(b.width == 3);
  CHECK(b.height == 2);
  CHECK(b.state == std::vector<CS>{CS::kFree, CS::kFree, CS::kUnknown,  //
                                   CS::kUnknown, CS::kUnknown, CS::kFree});
  CHECK(b.top == std::vector<int32_t>(6, kNo));
  band.band_min_m = 5.0;  // above every cell
  band.band_max_m = 6.0;
  CHECK(rasterizeTopDown(map, band).state == std::vector<CS>(6, CS::kUnknown));

  // Merging: at most 2 columns per side takes 2 x 2 blocks: x 2-3 | 4, y -1..0.
  TopDownRasterOptions merged;
  merged.max_columns = 2;
  const TopDownRaster m = rasterizeTopDown(map, merged);
  CHECK(m.merge == 2);
  CHECK(m.width == 2);
  CHECK(m.height == 1);
  CHECK(m.state == std::vector<CS>{CS::kOccupied, CS::kOccupied});
  CHECK(m.top == std::vector<int32_t>{4, -2});

  // Up axis -z: right = y, up = x, height = -z.
  TopDownRasterOptions down;
  down.up_axis = "-z";
  const TopDownRaster d = rasterizeTopDown(map, down);
  CHECK(d.width == 2);                             // y -1..0
  CHECK(d.height == 3);                            // x 2..4
  CHECK(d.state[d.index(0, 0)] == CS::kOccupied);  // (x 2, y -1)
  CHECK(d.top[d.index(0, 0)] == 0);                // highest of -0, -4: 0
  CHECK(d.top[d.index(0, 2)] == 2);                // (x 4, y -1) at z -2: height 2

  CHECK(rasterizeTopDown(mapping::OccupancyMap(config)).width == 0);
  TopDownRasterOptions bad;
  bad.up_axis = "down";
  bad.max_columns = -1;
  bad.band_min_m = 1.0;
  bad.band_max_m = 0.0;
  REQUIRE_THROWS_WITH(rasterizeTopDown(map, bad), Catch::Contains("up_axis") &&
                                                      Catch::Contains("max_columns") &&
                                                      Catch::Contains("band_max_m"));
}

TEST_CASE("rasterizeTopDown agrees with a per-cell state query over the whole box",
          "[image][topdown]") {
  // Oracle: every key of the known bounds asked through OccupancyMap::state (a hash lookup per
  // cell, not the block iteration the raster uses), columns reduced by hand.
  mapping::MapConfig config;
  config.resolution_m = 0.2;
  mapping::OccupancyMap map(config);
  std::mt19937 g(11);
  std::uniform_int_distribution<int> coord(-9, 12), z(-4, 6), coin(0, 2);
  for (int i = 0; i < 600; ++i) {
    map.setLogOdds({coord(g), coord(g), z(g)}, coin(g) == 0 ? 1.5f : -1.5f);
  }
  mapping::VoxelKey lo, hi;
  REQUIRE(map.knownBounds(&lo, &hi));
  for (const int max_columns : {0, 7}) {
    for (const auto& [band_lo, band_hi] : {std::pair<double, double>{-1e9, 1e9}, {-0.3, 0.5}}) {
      TopDownRasterOptions o;
      o.max_columns = max_columns;
      if (band_lo > -1e9) {
        o.band_min_m = band_lo;
        o.band_max_m = band_hi;
      }
      INFO("max_columns " << max_columns << " band " << band_lo << ".." << band_hi);
      const TopDownRaster r = rasterizeTopDown(map, o);
      const int merge = r.merge;
      const int nx = hi.x - lo.x + 1, ny = hi.y - lo.y + 1;
      CHECK(r.width == (nx + merge - 1) / merge);
      CHECK(r.height == (ny + merge - 1) / merge);
      if (max_columns > 0) {
        CHECK(std::max(r.width, r.height) <= max_columns);
        CHECK((merge == 1 || (std::max(nx, ny) + merge - 2) / (merge - 1) > max_columns));
      }
      const auto kz0 = static_cast<int64_t>(std::floor(band_lo / 0.2));
      const auto kz1 = static_cast<int64_t>(std::floor(band_hi / 0.2));
      for (int cv = 0; cv < r.height; ++cv) {
        for (int cu = 0; cu < r.width; ++cu) {
          ColumnState s = ColumnState::kUnknown;
          int32_t top = TopDownRaster::kNoTop;
          for (int x = lo.x + cu * merge; x < lo.x + (cu + 1) * merge && x <= hi.x; ++x) {
            for (int y = lo.y + cv * merge; y < lo.y + (cv + 1) * merge && y <= hi.y; ++y) {
              for (auto kz = static_cast<int32_t>(std::max<int64_t>(lo.z, kz0));
                   kz <= std::min<int64_t>(hi.z, kz1); ++kz) {
                const mapping::CellState c = map.state({x, y, kz});
                if (c == mapping::CellState::kOccupied) {
                  s = ColumnState::kOccupied;
                  top = std::max(top, kz);
                } else if (c == mapping::CellState::kFree && s == ColumnState::kUnknown) {
                  s = ColumnState::kFree;
                }
              }
            }
          }
          CHECK(r.state[r.index(cu, cv)] == s);
          CHECK(r.top[r.index(cu, cv)] == top);
        }
      }
    }
  }
}

TEST_CASE("writeTopDownPng refuses more pixels per cell than max_pixels", "[image][topdown]") {
  // It looped forever before: no merge makes one 64-pixel cell fit 10 pixels.
  mapping::OccupancyMap map;
  map.setLogOdds({0, 0, 0}, 1.0f);
  TopDownImageOptions o;
  o.max_pixels = 10;
  o.pixels_per_cell = 64;
  REQUIRE_THROWS_WITH(writeTopDownPng(map, "/tmp/never_written.png", o),
                      Catch::Contains("pixels_per_cell") && Catch::Contains("max_pixels"));
}
