// Buffer reuse, checked by counting heap allocations: once its buffers have grown, reading a
// PCD into an existing cloud, and a FramePrefetcher handing out frames, allocate nothing. The
// oracle is the allocation count itself (operator new is replaced in this test binary to count
// calls); the values read are checked against PCL in test_pcd_pcl.cpp. Skipped under
// AddressSanitizer, which must keep its own operator new.
#include <atomic>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <new>

#include "csqmi/io/pcd.hpp"
#include "csqmi/io/sequence.hpp"
#include "io_test_support.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define CSQMI_COUNT_ALLOCATIONS 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define CSQMI_COUNT_ALLOCATIONS 0
#endif
#endif
#ifndef CSQMI_COUNT_ALLOCATIONS
#define CSQMI_COUNT_ALLOCATIONS 1
#endif

#if CSQMI_COUNT_ALLOCATIONS
namespace {
std::atomic<size_t> g_allocations{0};
}
void* operator new(size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }
void operator delete[](void* p, size_t) noexcept { std::free(p); }

using namespace csqmi;
using namespace csqmi::io;

namespace {
const std::string kData = CSQMI_DATA_DIR;
const std::string kLiving = kData + "/sequences/slambook2_living_room/pcd_stride2";
}  // namespace

TEST_CASE("a warm readPcdInto allocates nothing", "[pcd][reuse]") {
  test::TempDir dir;
  // A binary x y z file (read straight into the points) besides the compressed real frames.
  std::vector<Eigen::Vector3f> pts(20000, Eigen::Vector3f(1.0f, 2.0f, 3.0f));
  const std::string binary = dir.file("xyz.pcd");
  writePcd(binary, pts);
  const std::vector<std::string> files = {kLiving + "/1.pcd", kLiving + "/2.pcd", binary,
                                          kLiving + "/3.pcd"};
  PcdCloud cloud;
  PcdReadBuffers buffers;
  for (const std::string& f : files) readPcdInto(f, &cloud, &buffers);  // warm-up
  for (const std::string& f : files) readPcdInto(f, &cloud, &buffers);
  const size_t capacity = buffers.capacityBytes();
  const Eigen::Vector3f* storage = cloud.points.data();
  const size_t before = g_allocations.load();
  for (int pass = 0; pass < 3; ++pass) {
    for (const std::string& f : files) readPcdInto(f, &cloud, &buffers);
  }
  CHECK(g_allocations.load() - before == 0);
  CHECK(buffers.capacityBytes() == capacity);
  CHECK(cloud.points.data() == storage);
  CHECK(cloud.points.size() == 55750);  // POINTS of 3.pcd, the last file read
}

TEST_CASE("a warm FramePrefetcher allocates nothing per frame", "[sequence][reuse]") {
  // The same file eight times: after the first frames have grown the ring's slots, later
  // frames reuse them.
  const std::vector<std::string> inputs(8, kLiving + "/3.pcd");
  const auto source = openSequence(inputs);
  for (size_t ahead : {size_t{0}, size_t{1}}) {
    FramePrefetcher frames(*source, ahead);
    size_t n = 0, after_warm_up = 0, points = 0;
    while (const Frame* f = frames.next()) {
      points += f->S_points.size();  // no Catch assertion in the loop: they allocate
      if (++n == 3) after_warm_up = g_allocations.load();
    }
    const size_t allocations = g_allocations.load() - after_warm_up;
    INFO(ahead << " frame(s) ahead");
    CHECK(n == 8);
    CHECK(points == 8 * 55750);  // POINTS of 3.pcd
    CHECK(allocations == 0);
  }
}
#endif
