#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz with clang-14 (-fsanitize=fuzzer,address,undefined;
# the libraries with fuzzer-no-link) and runs each for a fixed time, one after the other.
#   scripts/fuzz.sh                      smoke: every target 10 s
#   scripts/fuzz.sh --seconds 600        every target 600 s
#   scripts/fuzz.sh --targets "pcd tum"  only these (pcd tum graph octomap map_file options
#                                        plan_config world)
#   scripts/fuzz.sh --merge              afterwards, merge the new inputs into tests/fuzz/corpus/
#                                        (-merge=1: only inputs that add coverage are kept)
#   BUILD=dir (default build-fuzz), JOBS=n (default nproc)
# New inputs go to $BUILD/fuzz-out/<target>/ (the checked-in corpus is only read); crashes to
# $BUILD/fuzz-out/<target>-crash-*. Exit status 1 when any target crashed, hung or leaked.
# Per target it prints: executions, coverage (libFuzzer's cov: edges and ft: features) and the
# path of any crash input. Docs: docs/fuzzing.md.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
SECONDS_PER_TARGET=10
TARGETS="pcd tum graph octomap map_file options plan_config world"
MERGE=0
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) SECONDS_PER_TARGET=$2; shift 2 ;;
    --targets) TARGETS=$2; shift 2 ;;
    --merge) MERGE=1; shift ;;
    *) echo "fuzz.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
BUILD=${BUILD:-build-fuzz}
case "$BUILD" in /*) ;; *) BUILD="$ROOT/$BUILD" ;; esac
JOBS=${JOBS:-$(nproc)}
CC=${CC_FUZZ:-clang-14}
CXX=${CXX_FUZZ:-clang++-14}
command -v "$CXX" > /dev/null || { echo "fuzz.sh needs $CXX: apt-get install clang-14 libclang-rt-14-dev"; exit 1; }

start=$(date +%s)
# -O1 -g1: fast to build, still fast to fuzz, line numbers in reports. The sanitizers abort on
# the first report so that libFuzzer records the input.
SAN="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER="$CC" -DCMAKE_CXX_COMPILER="$CXX" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DCMAKE_C_FLAGS="$SAN" -DCMAKE_CXX_FLAGS="$SAN" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DBUILD_SHARED_LIBS=OFF -DCSQMI_BUILD_FUZZ=ON -DCSQMI_BUILD_TESTS=OFF -DCSQMI_BUILD_BENCH=OFF \
  -DCSQMI_BUILD_APPS=ON > "$BUILD.configure.log" 2>&1 || { cat "$BUILD.configure.log"; exit 1; }
BINS=()
for t in $TARGETS; do BINS+=("fuzz_$t"); done
cmake --build "$BUILD" -j"$JOBS" --target "${BINS[@]}"
built=$(date +%s)
echo "fuzz: build $(( built - start )) s"

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:allocator_may_return_null=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
failed=0
for t in $TARGETS; do
  out="$BUILD/fuzz-out/$t"
  mkdir -p "$out"
  log="$BUILD/fuzz-out/$t.log"
  rc=0
  # New inputs go to $out (first directory); the checked-in corpus is read only.
  "$BUILD/tests/fuzz/fuzz_$t" -max_total_time="$SECONDS_PER_TARGET" -rss_limit_mb=2048 \
    -timeout=10 -max_len=65536 -print_final_stats=1 \
    -artifact_prefix="$BUILD/fuzz-out/$t-" "$out" "tests/fuzz/corpus/$t" > "$log" 2>&1 || rc=$?
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  cov=$(grep -E '#[0-9]+' "$log" | grep -o 'cov: [0-9]* ft: [0-9]*' | tail -1 || true)
  crash=$(grep -o "Test unit written to .*" "$log" | sed 's/Test unit written to //' || true)
  printf "fuzz %-12s %ss execs %-9s %-22s %s\n" "$t" "$SECONDS_PER_TARGET" "$execs" "${cov:-cov: ?}" \
    "${crash:+CRASH $crash}"
  if [ "$rc" -ne 0 ]; then
    failed=1
    echo "fuzz $t: exit $rc, log $log" >&2
    grep -E "ERROR: |SUMMARY: |runtime error" "$log" | head -5 >&2 || true
  fi
  if [ "$MERGE" = 1 ]; then
    "$BUILD/tests/fuzz/fuzz_$t" -merge=1 -rss_limit_mb=2048 -timeout=10 "tests/fuzz/corpus/$t" "$out" \
      > "$log.merge" 2>&1 || { echo "fuzz $t: merge failed, see $log.merge" >&2; failed=1; }
  fi
done
echo "fuzz: done in $(( $(date +%s) - start )) s (build $(( built - start )) s)"
exit "$failed"
