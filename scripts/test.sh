#!/usr/bin/env bash
# Sets up (Debian packages), builds and runs the whole test suite, then installs the package and
# builds a consumer project that links only csqmi::mapping against it.
#   scripts/test.sh              Release build in build/, ctest, install + consumer
#   scripts/test.sh --sanitize   the same suite built with -fsanitize=address,undefined (build-asan/)
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
JOBS=${JOBS:-$(nproc)}

./scripts/setup.sh

BUILD=build
EXTRA=()
TYPE=Release
if [ "${1:-}" = "--sanitize" ]; then
  BUILD=build-asan
  TYPE=RelWithDebInfo
  EXTRA=(-DCSQMI_SANITIZE=address,undefined -DCSQMI_BUILD_BENCH=OFF)
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
fi

cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=$TYPE -DCSQMI_BUILD_TESTS=ON "${EXTRA[@]}" > "$BUILD.configure.log" 2>&1 \
  || { cat "$BUILD.configure.log"; exit 1; }
cmake --build "$BUILD" -j"$JOBS"
(cd "$BUILD" && ctest --output-on-failure -j"$JOBS")

if [ "${1:-}" != "--sanitize" ]; then
  PREFIX="$ROOT/$BUILD/install"
  rm -rf "$PREFIX" "$BUILD/consumer"
  cmake --install "$BUILD" --prefix "$PREFIX" > /dev/null
  cmake -S tests/consumer -B "$BUILD/consumer" -DCMAKE_PREFIX_PATH="$PREFIX" -DCMAKE_BUILD_TYPE=Release > /dev/null
  cmake --build "$BUILD/consumer" -j"$JOBS" > /dev/null
  "$BUILD/consumer/consumer"
  # The quick-start examples (docs/quickstart.md): a project of their own, built against the
  # installed package and run on bundled data; each checks its results and exits non-zero if one
  # is wrong.
  rm -rf "$BUILD/examples"
  cmake -S examples -B "$BUILD/examples" -DCMAKE_PREFIX_PATH="$PREFIX" -DCMAKE_BUILD_TYPE=Release > /dev/null
  cmake --build "$BUILD/examples" -j"$JOBS" > /dev/null
  SEQ=data/sequences/slambook2_living_room/pcd_stride2
  EXAMPLES_OUT=$(mktemp -d /tmp/csqmi_examples_XXXXXX)
  "$BUILD/examples/map_sequence" "$SEQ"
  "$BUILD/examples/map_pcl_clouds" "$SEQ"
  "$BUILD/examples/query_map" "$SEQ"
  "$BUILD/examples/save_load_export" "$SEQ" "$EXAMPLES_OUT"
  "$BUILD/examples/score_poses" data/worlds/geb079.bt
  rm -rf "$EXAMPLES_OUT"
  # The CLI rejects bad input with a non-zero exit and a message (smoke check of the app itself;
  # the detailed bad-input matrix is in tests/).
  if "$BUILD/apps/csqmi/csqmi" map --input /nonexistent --output /tmp/x.csqmi 2>/dev/null; then
    echo "csqmi map accepted a missing input"; exit 1
  fi
  echo "installed-package consumer: OK"
fi
