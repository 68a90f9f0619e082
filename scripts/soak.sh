#!/usr/bin/env bash
# Soak runs of the reliability issue (docs/reliability.md, "Soak"). Not part of CI: an estimated
# 15-20 minutes on 2 idle cores (--quick: 1.4 minutes measured). Writes everything under OUT
# (default out/soak):
#   1. soak_map: 10,000 frames through the `csqmi map` pipeline, RSS next to the map's size every
#      100 frames (soak_map.csv, soak_map.png);
#   2. `csqmi map` itself on the same 10,000 frames under /usr/bin/time -v: peak RSS against the
#      final map's memory (csqmi_map.time, csqmi_map.json);
#   3. soak_explore: exploration runs back to back to 2 h of simulated time, RSS once a simulated
#      minute (soak_explore.csv, soak_explore.png);
#   4. heaptrack on a 10-minute (simulated) soak_explore: bytes leaked at exit (heaptrack.txt).
#   scripts/soak.sh [OUT] [--quick]     --quick: 1,000 frames, 20 simulated minutes, no heaptrack
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=out/soak
QUICK=0
for a in "$@"; do
  case "$a" in
    --quick) QUICK=1 ;;
    -*) echo "soak.sh: unknown flag $a"; exit 2 ;;
    *) OUT=$a ;;
  esac
done
FRAMES=10000; EXPLORE_S=7200
[ $QUICK -eq 1 ] && { FRAMES=1000; EXPLORE_S=1200; }
./scripts/setup.sh
if [ $QUICK -eq 0 ] && ! command -v heaptrack > /dev/null; then
  apt-get install -y --no-install-recommends heaptrack
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > build.configure.log
cmake --build build -j"$(nproc)" --target soak_map soak_explore csqmi
mkdir -p "$OUT"
# Debian's interpreter has python3-matplotlib; one earlier on PATH (pyenv, a venv) may not.
PY=python3
[ -x /usr/bin/python3 ] && PY=/usr/bin/python3

echo "== soak_map: $FRAMES frames"
build/bench/mapping/soak_map "$OUT/map" --frames $FRAMES | tee "$OUT/soak_map.txt"
"$PY" scripts/plot_soak.py map "$OUT/map/soak_map.csv" "$OUT/soak_map.png"

echo "== csqmi map on the same $FRAMES frames"
mapfile -t INPUTS < "$OUT/map/inputs.txt"
/usr/bin/time -v -o "$OUT/csqmi_map.time" build/apps/csqmi/csqmi map --input "${INPUTS[@]}" \
  --trajectory "$OUT/map/trajectory.txt" --output "$OUT/map/map.csqmi" \
  --summary "$OUT/csqmi_map.json" > "$OUT/csqmi_map.txt"
"$PY" - "$OUT/csqmi_map.time" "$OUT/csqmi_map.json" <<'EOF'
import json, re, sys
peak_kib = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", open(sys.argv[1]).read()).group(1))
map_bytes = json.load(open(sys.argv[2]))["memory_bytes"]
print("csqmi map: peak RSS %.1f MiB, final map %.1f MiB, peak - map %.1f MiB"
      % (peak_kib / 1024, map_bytes / 1048576, peak_kib / 1024 - map_bytes / 1048576))
EOF

echo "== soak_explore: $EXPLORE_S s simulated"
build/bench/sim/soak_explore "$OUT/soak_explore.csv" --total-time $EXPLORE_S | tee "$OUT/soak_explore.txt"
"$PY" scripts/plot_soak.py explore "$OUT/soak_explore.csv" "$OUT/soak_explore.png"

if [ $QUICK -eq 0 ]; then
  echo "== heaptrack: soak_explore, 600 s simulated"
  rm -f "$OUT"/heaptrack.soak_explore.*
  heaptrack -o "$OUT/heaptrack.soak_explore" build/bench/sim/soak_explore "$OUT/heaptrack_run.csv" \
    --total-time 600 > "$OUT/heaptrack_run.txt"
  heaptrack_print "$OUT"/heaptrack.soak_explore.* > "$OUT/heaptrack.txt" 2>&1 || true
  grep -E "^(total memory leaked|peak heap memory consumption|calls to allocation functions)" \
    "$OUT/heaptrack.txt" || tail -n 5 "$OUT/heaptrack.txt"
fi
echo "soak: outputs in $OUT"
