#!/usr/bin/env bash
# Whole-process benchmark: `csqmi map` against the PCL + liboctomap program octomap_map_pcds
# (bench/mapping/octomap_map_pcds.cpp: pcl::io::loadPCDFile + OcTree::insertPointCloud +
# writeBinary), both run as separate processes on the same PCD files with the same parameters
# (0.1 m, max range 4.5 m, OctoMap's sensor model), in both modes (default: one ray per point;
# discretize: one ray per distinct endpoint voxel). Each process is measured with /usr/bin/time
# (wall, user, system, minor page faults, peak RSS); runs are interleaved so that machine load
# hits every configuration alike, and medians over the runs are printed with OctoMap/csqmi ratios.
#
# Usage: scripts/bench_map_process.sh BUILD_DIR [--runs N] [--ref CSQMI_BINARY] [--threads N]
#                                     [--only synthetic|real]
#   BUILD_DIR   a Release build with -DCSQMI_BUILD_BENCH=ON (targets csqmi, make_synthetic_pcds,
#               octomap_map_pcds)
#   --runs N    runs per configuration (default 5)
#   --ref BIN   also time another csqmi binary (e.g. a build of an older commit)
#   --threads L comma-separated csqmi map --threads values, each timed as its own program
#               "csqmi-tN" (default: none given, i.e. csqmi's default, all idle cores)
# Datasets: 20 synthetic 640x480 binary PCD scans (tests/support/synthetic_room.hpp, written by
# make_synthetic_pcds into BUILD_DIR/bench_map_process/synthetic) and the two bundled real
# RGB-D sequences (data/sequences/*/pcd_stride2, 5 binary_compressed frames each).
set -euo pipefail
if [ $# -lt 1 ]; then
  sed -n '2,/^set -e/p' "$0" | sed 's/^# \{0,1\}//' | head -n -1
  exit 2
fi
BUILD=$(cd "$1" && pwd)
shift
RUNS=5
REF=""
THREADS=""
ONLY=""
while [ $# -gt 0 ]; do
  case $1 in
    --runs) RUNS=$2; shift 2 ;;
    --ref) REF=$2; shift 2 ;;
    --threads) THREADS=$2; shift 2 ;;
    --only) ONLY=$2; shift 2 ;;
    *) echo "bench_map_process.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
ROOT=$(cd "$(dirname "$0")/.." && pwd)
CSQMI=$BUILD/apps/csqmi/csqmi
GEN=$BUILD/bench/mapping/make_synthetic_pcds
OCTO=$BUILD/bench/mapping/octomap_map_pcds
for b in "$CSQMI" "$GEN" "$OCTO"; do
  [ -x "$b" ] || { echo "bench_map_process.sh: $b missing (build it first)" >&2; exit 1; }
done
WORK=$BUILD/bench_map_process
mkdir -p "$WORK/synthetic" "$WORK/out"
[ -f "$WORK/synthetic/scan_19.pcd" ] || "$GEN" "$WORK/synthetic" > /dev/null

declare -A DATA
NAMES=()
if [ "$ONLY" != "real" ]; then DATA[synthetic]=$WORK/synthetic; NAMES+=(synthetic); fi
if [ "$ONLY" != "synthetic" ]; then
  DATA[slambook2_living_room]=$ROOT/data/sequences/slambook2_living_room/pcd_stride2
  DATA[sun3d_studyroom]=$ROOT/data/sequences/sun3d_studyroom/pcd_stride2
  NAMES+=(slambook2_living_room sun3d_studyroom)
fi
TOOLS=()
if [ -n "$THREADS" ]; then
  for t in ${THREADS//,/ }; do TOOLS+=("csqmi-t$t"); done
else
  TOOLS+=(csqmi)
fi
TOOLS+=(octomap)
[ -n "$REF" ] && TOOLS+=(ref)

RAW=$WORK/raw.tsv
: > "$RAW"
echo "# $(date -u +%FT%TZ) $(uname -n), $(nproc) cores; load before: $(cut -d' ' -f1-3 /proc/loadavg)"
for run in $(seq 1 "$RUNS"); do
  for name in "${NAMES[@]}"; do
    for mode in discretize default; do
      flag=()
      [ $mode = discretize ] && flag=(--discretize)
      for tool in "${TOOLS[@]}"; do
        case $tool in
          csqmi) cmd=("$CSQMI" map --input "${DATA[$name]}" "${flag[@]}" --output "$WORK/out/m.csqmi") ;;
          csqmi-t*) cmd=("$CSQMI" map --input "${DATA[$name]}" "${flag[@]}" --threads "${tool#csqmi-t}" --output "$WORK/out/m.csqmi") ;;
          ref) cmd=("$REF" map --input "${DATA[$name]}" "${flag[@]}" --output "$WORK/out/r.csqmi") ;;
          octomap) cmd=("$OCTO" "${flag[@]}" --output "$WORK/out/o.bt" "${DATA[$name]}") ;;
        esac
        /usr/bin/time -o "$WORK/time.txt" -f "%e %U %S %R %M" "${cmd[@]}" > "$WORK/out/log" 2>&1 ||
          { echo "failed: ${cmd[*]}" >&2; cat "$WORK/out/log" >&2; exit 1; }
        echo "$name $mode $tool $(tail -n 1 "$WORK/time.txt")" >> "$RAW"
      done
    done
  done
done
echo "# load after: $(cut -d' ' -f1-3 /proc/loadavg); raw measurements: $RAW"

python3 - "$RAW" "$RUNS" <<'PY'
import sys, statistics as st
rows = [l.split() for l in open(sys.argv[1]) if l.strip()]
runs = int(sys.argv[2])
data = {}
for name, mode, tool, wall, user, sys_, flt, rss in rows:
    data.setdefault((name, mode, tool), []).append(
        (float(wall), float(user), float(sys_), int(flt), int(rss)))
med = lambda xs: st.median(xs)
def summary(key):
    v = data[key]
    return dict(wall=med([x[0] for x in v]), user=med([x[1] for x in v]), sys=med([x[2] for x in v]),
                cpu=med([x[1] + x[2] for x in v]), flt=med([x[3] for x in v]),
                rss=med([x[4] for x in v]) / 1024.0)
names = []
for n, _, _ in data:
    if n not in names: names.append(n)
tools = []
for _, _, t in data:
    if t not in tools: tools.append(t)
mine = [t for t in tools if t.startswith("csqmi")]
print(f"\nmedians over {runs} runs; wall/user/sys in s, minflt = minor page faults, RSS = peak MiB;"
      " sys% = system / (user + system)")
print("| data | mode | program | wall | user | sys | sys% | minflt | peak RSS |")
print("|---|---|---|---|---|---|---|---|---|")
for n in names:
    for mode in ("discretize", "default"):
        for t in tools:
            s = summary((n, mode, t))
            print(f"| {n} | {mode} | {t} | {s['wall']:.3f} | {s['user']:.3f} | {s['sys']:.3f} | "
                  f"{100 * s['sys'] / max(s['cpu'], 1e-9):.0f}% | {s['flt']:.0f} | {s['rss']:.1f} |")
print("\nratios OctoMap / csqmi (of the medians; > 1: csqmi faster)")
print("| data | mode | program | wall | user + sys |" + (" ref / it (wall) |" if "ref" in tools else ""))
print("|---|---|---|---|---|" + ("---|" if "ref" in tools else ""))
for n in names:
    for mode in ("discretize", "default"):
        o = summary((n, mode, "octomap"))
        for t in mine:
            c = summary((n, mode, t))
            line = f"| {n} | {mode} | {t} | {o['wall'] / c['wall']:.2f}x | {o['cpu'] / c['cpu']:.2f}x |"
            if "ref" in tools:
                r = summary((n, mode, "ref"))
                line += f" {r['wall'] / c['wall']:.2f}x |"
            print(line)
PY
