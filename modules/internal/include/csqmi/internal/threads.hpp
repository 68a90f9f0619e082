#pragma once
/// @file The one meaning of a thread count in csqmi (internal: not installed).
///
/// Every `num_threads` / `threads` setting of the libraries (the scan integrator, the planner,
/// the observable mask, the world's pose grid, ...) and every `--threads` flag means the same:
///   - n > 0: exactly n OpenMP threads (the configuration structs cap n at 256);
///   - 0: every core available to the process, i.e. OpenMP's default team size
///     (omp_get_max_threads()): OMP_NUM_THREADS when it is set, otherwise the number of CPUs in
///     the process's affinity mask (taskset, cgroup cpusets), which is what libgomp counts.
/// Results never depend on the count (each module's determinism tests check 1 against 2).
///
/// Header-only and for OpenMP-compiled sources only (every module that runs parallel loops links
/// OpenMP::OpenMP_CXX), so the answer cannot differ between translation units.
#ifndef _OPENMP
#error "csqmi/internal/threads.hpp needs a source compiled with OpenMP (link OpenMP::OpenMP_CXX)"
#endif
#include <omp.h>

#include <algorithm>

// Hidden: linked into several shared modules, these symbols must not be exported by any of them.
#pragma GCC visibility push(hidden)

namespace csqmi::internal {

/// The thread count a request of `requested` threads means (see the file comment): `requested`
/// itself when positive, every core available to the process for 0. Always >= 1.
[[nodiscard]] inline unsigned resolveThreads(unsigned requested) {
  return requested != 0 ? requested : static_cast<unsigned>(std::max(1, omp_get_max_threads()));
}

}  // namespace csqmi::internal

#pragma GCC visibility pop
