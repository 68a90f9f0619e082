// The one meaning of a thread count (csqmi/internal/threads.hpp): n > 0 is n; 0 is every core
// the process may use, checked against the CPU affinity mask (sched_getaffinity, an oracle
// outside OpenMP) or, when set, OMP_NUM_THREADS (the ctest "... OMP_NUM_THREADS=3" sets it).
#include <sched.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <string>

#include "csqmi/internal/threads.hpp"

using csqmi::internal::resolveThreads;

TEST_CASE("a positive thread count is taken as it is") {
  CHECK(resolveThreads(1) == 1);
  CHECK(resolveThreads(3) == 3);
  CHECK(resolveThreads(256) == 256);
}

TEST_CASE("0 threads means every core available to the process") {
  const char* env = std::getenv("OMP_NUM_THREADS");
  if (env != nullptr && *env != '\0') {
    CHECK(resolveThreads(0) == static_cast<unsigned>(std::stoul(env)));
  } else {
    cpu_set_t set;
    CPU_ZERO(&set);
    REQUIRE(sched_getaffinity(0, sizeof set, &set) == 0);
    CHECK(resolveThreads(0) == static_cast<unsigned>(CPU_COUNT(&set)));
  }
  CHECK(resolveThreads(0) >= 1);
}
