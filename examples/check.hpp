#pragma once
// The examples double as CI checks: scripts/test.sh builds them against the installed package
// and runs them on bundled data. Each check prints its result; main returns 1 if any failed.
#include <cstdio>

namespace example {

inline int failures = 0;

/// Prints "[ok] what" or "[FAILED] what" and counts failures.
inline void check(bool ok, const char* what) {
  std::printf("  [%s] %s\n", ok ? "ok" : "FAILED", what);
  failures += ok ? 0 : 1;
}

/// The exit code: 0 when every check passed.
inline int result() { return failures == 0 ? 0 : 1; }

}  // namespace example
