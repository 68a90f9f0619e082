#!/usr/bin/env bash
# Usage: determinism_test.sh CSQMI_BINARY DATA_DIR
# Determinism (docs/reliability.md): the same inputs and seed give byte-identical outputs on one
# thread, on two, and when run again on two: maps (csqmi map), plans (csqmi plan), exploration
# runs (csqmi explore) and comparisons (csqmi compare). The oracle is the one-thread run: the
# parallel code paths (OpenMP ray casting, the ranking thread pool, the observable mask's threads,
# the roadmap's parallel collision checks) must not change a single byte. Only wall-clock columns
# and fields are left out of the comparison (steps.csv wall_*, comparison.csv planning_mean_s,
# summary.json, runs.json). Prints "N passed, M failed".
set -u
CSQMI=$1
HERE=$(cd "$(dirname "$0")" && pwd)
DATA=$2
T=$(mktemp -d /tmp/csqmi_det_XXXXXX)
trap 'rm -rf "$T"' EXIT
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }
# same NAME A B: byte-identical files.
same() {
  if [ ! -s "$2" ] || [ ! -s "$3" ]; then bad "$1: missing or empty output ($2, $3)";
  elif cmp -s "$2" "$3"; then ok;
  else bad "$1: $2 and $3 differ"; cmp "$2" "$3" | head -n 1; fi
}
# A CSV without the columns whose header starts with wall_ (planning wall-clock times).
no_wall() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) keep[i] = ($i !~ /^wall_/) }
           { s = ""; for (i = 1; i <= NF; ++i) if (keep[i]) s = s $i ","; print s }' "$1"
}
run() { local log=$1; shift; "$@" > "$log" 2>&1 || { bad "run failed: $*"; tail -n 5 "$log"; }; }

# --- maps: 5 real frames, both integration modes ---
SEQ="$DATA/sequences/slambook2_living_room/pcd_stride2"
for mode in "" "--discretize"; do
  for r in t1 t2 t2again; do
    th=${r#t}; th=${th%again}
    run "$T/map_$r.log" "$CSQMI" map --input "$SEQ" $mode --threads "$th" --output "$T/map_$r.csqmi" \
      --export-bt "$T/map_$r.bt"
  done
  for r in t2 t2again; do
    same "map ${mode:-default} .csqmi, 1 thread vs $r" "$T/map_t1.csqmi" "$T/map_$r.csqmi"
    same "map ${mode:-default} .bt, 1 thread vs $r" "$T/map_t1.bt" "$T/map_$r.bt"
  done
done

# --- exploration: two rooms (voxel PCD), the CSQMI policy and nearest frontier ---
python3 "$HERE/two_rooms_pcd.py" "$T/world.pcd"
for policy in csqmi frontier; do
  for r in t1 t2 t2again; do
    th=${r#t}; th=${th%again}
    # Each run computes its own observable mask (a fresh cache), so the mask's threads count too.
    run "$T/ex_${policy}_$r.log" "$CSQMI" explore --world "$T/world.pcd" --start 1 1.5 0.5 0 \
      --max-time 150 --policy $policy --seed 3 --threads "$th" --cache "$T/cache_${policy}_$r" \
      --out "$T/ex_${policy}_$r"
  done
  # The run must have done something worth comparing: several steps and metrics rows.
  steps=$(($(wc -l < "$T/ex_${policy}_t1/steps.csv") - 1))
  [ "$steps" -ge 2 ] && ok || bad "explore $policy: only $steps planning steps, nothing to compare"
  for r in t2 t2again; do
    for f in metrics.csv path.csv map.csqmi map.bt observable.pcd; do
      same "explore $policy $f, 1 thread vs $r" "$T/ex_${policy}_t1/$f" "$T/ex_${policy}_$r/$f"
    done
    no_wall "$T/ex_${policy}_t1/steps.csv" > "$T/steps_t1.csv"
    no_wall "$T/ex_${policy}_$r/steps.csv" > "$T/steps_$r.csv"
    same "explore $policy steps.csv without wall_*, 1 thread vs $r" "$T/steps_t1.csv" "$T/steps_$r.csv"
  done
done

# --- plans: one step on the map an exploration cut off after 12 s left (many frontiers) ---
run "$T/ex_short.log" "$CSQMI" explore --world "$T/world.pcd" --start 1 1.5 0.5 0 --max-time 12 \
  --threads 1 --cache "$T/cache_short" --out "$T/ex_short"
for policy in csqmi mi; do
  for r in t1 t2 t2again; do
    th=${r#t}; th=${th%again}
    run "$T/plan_${policy}_$r.log" "$CSQMI" plan --map "$T/ex_short/map.csqmi" --policy $policy \
      --pose 1 1.5 0.5 0 --seed 5 --threads "$th" --out "$T/plan_${policy}_$r"
  done
  ranked=$(python3 -c 'import csv, sys; print(sum(1 for r in csv.DictReader(open(sys.argv[1])) if r["score"]))' \
    "$T/plan_${policy}_t1/candidates.csv" 2> /dev/null || echo 0)
  [ "$ranked" -ge 2 ] && ok || bad "plan $policy: only $ranked candidates ranked, nothing to compare"
  for r in t2 t2again; do
    for f in candidates.csv path.csv sensing.csv; do
      same "plan $policy $f, 1 thread vs $r" "$T/plan_${policy}_t1/$f" "$T/plan_${policy}_$r/$f"
    done
  done
done

# --- comparisons: csqmi compare, 2 starts x 2 policies, each run's outputs and the table ---
for r in t1 t2 t2again; do
  th=${r#t}; th=${th%again}
  run "$T/cmp_$r.log" "$CSQMI" compare --world "$T/world.pcd" --max-time 40 --seeds 2 \
    --policies csqmi,frontier --threads "$th" --cache "$T/cache_cmp_$r" --out "$T/cmp_$r"
done
for r in t2 t2again; do
  for run_dir in seed1_csqmi seed1_frontier seed2_csqmi seed2_frontier; do
    for f in metrics.csv path.csv map.csqmi; do
      same "compare $run_dir/$f, 1 thread vs $r" "$T/cmp_t1/$run_dir/$f" "$T/cmp_$r/$run_dir/$f"
    done
  done
  # The table without its one wall-clock column (planning seconds per step).
  for x in t1 $r; do
    awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) keep[i] = ($i != "planning_mean_s") }
             { s = ""; for (i = 1; i <= NF; ++i) if (keep[i]) s = s $i ","; print s }' \
      "$T/cmp_$x/comparison.csv" > "$T/comparison_$x.csv"
  done
  same "compare comparison.csv without planning_mean_s, 1 thread vs $r" "$T/comparison_t1.csv" \
    "$T/comparison_$r.csv"
done

echo "determinism: $pass passed, $fail failed"
[ $fail -eq 0 ]
