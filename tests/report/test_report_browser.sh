#!/usr/bin/env bash
# Usage: test_report_browser.sh CSQMI_BINARY
# The HTML run reports in a real browser (web/test/report.test.mjs: Debian's chromium, headless,
# driven by puppeteer-core from web/node_modules). Makes the runs it opens: a 30 s exploration of
# fr_078_tidyup.bt with --report, a plan on that run's map, a copy of the run without
# map_history.bin (an older run), and a one-seed comparison; then `node --test`.
# REPORT_SCREENSHOT=FILE also saves the explore report's screenshot there (docs/report.md).
set -euo pipefail
CSQMI=$(realpath "$1")
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
WEB=$ROOT/web
CHROMIUM=${CHROMIUM:-/usr/bin/chromium}
[ -x "$CHROMIUM" ] || { echo "FAIL: $CHROMIUM missing (scripts/setup.sh installs chromium)"; exit 1; }
[ -f "$WEB/node_modules/puppeteer-core/package.json" ] \
  || { echo "FAIL: web/node_modules lacks puppeteer-core (scripts/setup.sh runs npm ci in web/)"; exit 1; }
T=$(mktemp -d /tmp/csqmi_report_test_XXXXXX)
trap 'rm -rf "$T"' EXIT
CACHE=${CSQMI_TEST_CACHE:-$HOME/.cache/csqmi}
WORLD=$ROOT/data/worlds/fr_078_tidyup.bt

"$CSQMI" explore --world "$WORLD" --robot ground --policy csqmi --start -8.425 3.275 0.5 0 \
  --seed 1 --max-time 30 --cache "$CACHE" --out "$T/ex" --report > "$T/ex.log" 2>&1 \
  || { cat "$T/ex.log"; exit 1; }
for f in report.html map_history.bin step_candidates.csv; do
  [ -s "$T/ex/$f" ] || { echo "FAIL: explore --report did not write $f"; exit 1; }
done
# A plan from where the run ended, on its map.
read -r X Y Z YAW < <(tail -1 "$T/ex/path.csv" | awk -F, '{print $2, $3, $4, $5}')
"$CSQMI" plan --map "$T/ex/map.csqmi" --pose "$X" "$Y" "$Z" "$YAW" --out "$T/plan" > "$T/plan.log" 2>&1 \
  || { cat "$T/plan.log"; exit 1; }
[ -s "$T/plan/clusters.csv" ] || { echo "FAIL: csqmi plan wrote no clusters.csv"; exit 1; }
# clusters.csv against the planner's own counts (summary.json): one row per cluster, every
# candidate counted once under its cluster, the chosen action's cluster marked once.
/usr/bin/python3 - "$T/plan" <<'PY' || exit 1
import csv, json, sys
d = sys.argv[1]
counts = json.load(open(d + "/summary.json"))["counts"]
rows = list(csv.DictReader(open(d + "/clusters.csv")))
cands = list(csv.DictReader(open(d + "/candidates.csv")))
ok = (len(rows) == counts["clusters"] and sum(int(r["candidates"]) for r in rows) == len(cands)
      and sum(int(r["chosen"]) for r in rows) == sum(int(c["chosen"]) for c in cands))
if not ok:
    sys.exit("FAIL: clusters.csv disagrees with summary.json / candidates.csv")
PY
"$CSQMI" report "$T/plan" > /dev/null
# An older run: no map history, no step candidates.
cp -r "$T/ex" "$T/old"
rm "$T/old/map_history.bin" "$T/old/step_candidates.csv" "$T/old/report.html"
"$CSQMI" report "$T/old" > /dev/null 2>&1
# A comparison: one start, two policies, 8 s each; --report writes the index and each run's report.
if [ "${REPORT_SKIP_COMPARE:-0}" != 1 ]; then
  "$CSQMI" compare --world "$WORLD" --robot ground --seeds 1 --max-time 8 --cache "$CACHE" \
    --out "$T/cmp" --report > "$T/cmp.log" 2>&1 || { cat "$T/cmp.log"; exit 1; }
  [ -s "$T/cmp/index.html" ] || { echo "FAIL: compare --report wrote no index.html"; exit 1; }
  export REPORT_COMPARE=$T/cmp
fi

# Bad input: a non-zero exit, a message naming the problem, no report written.
fail=0
expect() {  # expect CODE PATTERN -- command...
  local code=$1 pat=$2; shift 3
  local out rc=0
  out=$("$@" 2>&1) || rc=$?
  if [ "$rc" != "$code" ] || ! grep -q -- "$pat" <<< "$out"; then
    echo "FAIL: '$*' exited $rc (want $code), output: $out"; fail=1
  fi
}
expect 1 "not a directory" -- "$CSQMI" report "$T/nonexistent"
mkdir -p "$T/empty"
expect 1 "not a csqmi run directory" -- "$CSQMI" report "$T/empty"
expect 2 "give the run directory" -- "$CSQMI" report
expect 2 "only with --dump-counts" -- "$CSQMI" report "$T/ex" --at 3
expect 2 "is not a finite number" -- "$CSQMI" report "$T/ex" --dump-counts --at x
cp -r "$T/ex" "$T/bad"
rm -f "$T/bad/report.html"
head -c 100 "$T/ex/map_history.bin" > "$T/bad/map_history.bin"
expect 1 "map_history.bin.*truncated" -- "$CSQMI" report "$T/bad"
[ ! -e "$T/bad/report.html" ] || { echo "FAIL: a report was written from a bad history"; fail=1; }
echo '{"status": ' > "$T/bad/summary.json"
expect 1 "summary.json.*not valid JSON" -- "$CSQMI" report "$T/bad"
# --dump-counts: one row per recording time, each equal to the single-time query.
"$CSQMI" report "$T/ex" --dump-counts > "$T/counts.csv"
rows=$(($(wc -l < "$T/counts.csv") - 1))
[ "$rows" -gt 20 ] || { echo "FAIL: --dump-counts gave $rows rows"; fail=1; }
for n in 2 $((rows / 2)) $((rows + 1)); do
  line=$(sed -n "${n}p" "$T/counts.csv")
  t=${line%%,*}
  at=$("$CSQMI" report "$T/ex" --dump-counts --at "$t" | tail -1)
  [ "$at" = "$line" ] || { echo "FAIL: --dump-counts --at $t gave '$at', the table '$line'"; fail=1; }
done
[ "$fail" = 0 ] || exit 1

export CSQMI CHROMIUM REPORT_EXPLORE=$T/ex REPORT_PLAN=$T/plan REPORT_OLD=$T/old
cd "$WEB"
node --test test/
