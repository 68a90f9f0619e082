#!/usr/bin/env bash
# Size limits of the planning module's sources (issue 15):
#  - no file in modules/planning/src is over 600 lines;
#  - no function there is over 80 lines: clang-tidy's readability-function-size (LineThreshold 80),
#    the only check run, as errors, over every .cpp of modules/planning/src and the private headers
#    next to them.
# The checks and their options are passed on the command line, so no .clang-tidy file is read and
# the rest of the project is not affected.
#   scripts/lint.sh              uses build/ (configured here with compile commands if needed)
#   BUILD=dir scripts/lint.sh    another build directory
#   JOBS=n                       parallel clang-tidy processes (default: nproc)
# Exits 0 when clean, 1 on any finding (each printed with its file and line), 2 when it cannot run.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
JOBS=${JOBS:-$(nproc)}
SRC=modules/planning/src
MAX_FILE_LINES=600
MAX_FUNCTION_LINES=80

TIDY=""
for t in clang-tidy-14 clang-tidy; do
  if command -v "$t" > /dev/null; then
    TIDY=$t
    break
  fi
done
if [ -z "$TIDY" ]; then
  echo "lint: clang-tidy not found (scripts/setup.sh installs clang-tidy-14)" >&2
  exit 2
fi

mapfile -t SOURCES < <(find "$SRC" -maxdepth 1 -name '*.cpp' | sort)
if [ ${#SOURCES[@]} -eq 0 ]; then
  echo "lint: no .cpp in $SRC" >&2
  exit 2
fi

# The compile commands: configure (no build) when the database is missing or lacks a source (the
# module globs its sources at configure time).
DB="$BUILD/compile_commands.json"
need_configure=0
if [ ! -f "$DB" ]; then
  need_configure=1
else
  for f in "${SOURCES[@]}"; do
    if ! grep -q "\"file\": \"$(pwd)/$f\"" "$DB"; then
      need_configure=1
      break
    fi
  done
fi
if [ $need_configure -eq 1 ]; then
  args=(-S . -B "$BUILD" -DCMAKE_EXPORT_COMPILE_COMMANDS=ON)
  # A new build directory gets the project's usual configuration; an existing one keeps its own.
  if [ ! -f "$BUILD/CMakeCache.txt" ]; then
    args+=(-DCMAKE_BUILD_TYPE=Release -DCSQMI_BUILD_TESTS=OFF -DCSQMI_BUILD_BENCH=OFF)
  fi
  echo "lint: configuring $BUILD for its compile commands"
  cmake "${args[@]}" > "$BUILD.lint-configure.log" 2>&1 ||
    { cat "$BUILD.lint-configure.log"; echo "lint: cmake failed" >&2; exit 2; }
fi

start=$(date +%s)
findings=0

# 1. File length.
while read -r n f; do
  if [ "$n" -gt $MAX_FILE_LINES ]; then
    echo "$f: error: $n lines, more than $MAX_FILE_LINES [file-length]"
    findings=$((findings + 1))
  fi
done < <(find "$SRC" -maxdepth 1 -type f \( -name '*.cpp' -o -name '*.hpp' \) -print0 |
  sort -z | xargs -0 wc -l | grep -v ' total$')

# 2. Function length. One clang-tidy per source, in parallel; a finding in a private header is
# reported once however many sources include it.
CONFIG="{Checks: '-*,readability-function-size', WarningsAsErrors: 'readability-function-size',
  HeaderFilterRegex: '/$SRC/[^/]*$',
  CheckOptions: [{key: readability-function-size.LineThreshold, value: $MAX_FUNCTION_LINES}]}"
out=$(mktemp)
trap 'rm -f "$out"' EXIT
set +e
printf '%s\0' "${SOURCES[@]}" |
  xargs -0 -n 1 -P "$JOBS" "$TIDY" -p "$BUILD" --quiet -checks='-*,readability-function-size' \
    -config="$CONFIG" > "$out" 2>&1
tidy_status=$?
set -e
# Findings: "file:line:col: error: function 'f' exceeds recommended size/complexity thresholds
# [...]", then notes at the same place ("N lines including whitespace and comments (threshold
# 80)"); printed as one line each.
tidy_findings=$(awk '
  function flush() { if (loc != "") print loc ": error: function " fn " too long: " why \
    " [readability-function-size]"; loc = "" }
  / error: function .* exceeds recommended size/ { flush(); loc = $1; sub(/:$/, "", loc);
    fn = $0; sub(/.* error: function /, "", fn); sub(/ exceeds .*/, "", fn); why = ""; next }
  loc != "" && index($0, loc ": note: ") == 1 { n = substr($0, length(loc) + 9);
    why = why == "" ? n : why "; " n; next }
  END { flush() }
' "$out" | sed "s|^$(pwd)/||" | sort -u)
other_errors=$(grep ': error: ' "$out" | grep -v 'exceeds recommended size' | sed "s|^$(pwd)/||" |
  sort -u || true)
if [ -n "$tidy_findings" ]; then
  echo "$tidy_findings"
  findings=$((findings + $(echo "$tidy_findings" | wc -l)))
fi
if [ -n "$other_errors" ]; then
  # Compile errors are findings too: clang could not parse the source, so its size went unchecked.
  echo "lint: clang could not compile these (their functions were not measured):"
  echo "$other_errors"
  findings=$((findings + $(echo "$other_errors" | wc -l)))
fi
if [ $tidy_status -ne 0 ] && [ $findings -eq 0 ]; then
  cat "$out"
  echo "lint: $TIDY failed (status $tidy_status) without a finding" >&2
  exit 2
fi

secs=$(( $(date +%s) - start ))
if [ $findings -gt 0 ]; then
  echo "lint: $findings finding(s) in $SRC (files at most $MAX_FILE_LINES lines, functions at most" \
    "$MAX_FUNCTION_LINES lines; $TIDY, ${#SOURCES[@]} sources, $secs s)"
  exit 1
fi
echo "lint: $SRC clean (${#SOURCES[@]} sources, files <= $MAX_FILE_LINES lines, functions <=" \
  "$MAX_FUNCTION_LINES lines; $TIDY, $secs s)"
