#!/usr/bin/env bash
# Usage: write_fail_test.sh CSQMI_BINARY DATA_DIR
# A write that fails midway (docs/reliability.md, "disk full"): the file-size limit (ulimit -f,
# with SIGXFSZ ignored, so write() fails with EFBIG as it would with ENOSPC on a full disk) is set
# below the size of the outputs. Each command must exit non-zero with a message naming the file
# and the failed write, leave every earlier output byte for byte as it was, and leave no
# temporary and no partial file behind. Unprivileged: no full file system needed.
set -u
CSQMI=$1
DATA=$2
HERE=$(cd "$(dirname "$0")" && pwd)
T=$(mktemp -d /tmp/csqmi_wfail_XXXXXX)
trap 'rm -rf "$T"' EXIT
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }
SEQ="$DATA/sequences/slambook2_living_room/pcd_stride2"
FIRST="$SEQ/$(ls "$SEQ" | head -n 1)"
# limited KIB CMD...: runs CMD with files limited to KIB KiB; sets $rc, output in $T/run.log.
limited() {
  local kib=$1
  shift
  (trap '' XFSZ; ulimit -f $((kib * 2)); "$@") > "$T/run.log" 2>&1
  rc=$?
}
# no_leftovers DIR NAME...: DIR holds exactly the names given.
no_leftovers() {
  local dir=$1 f base n known
  shift
  for f in "$dir"/* "$dir"/.[!.]*; do
    [ -e "$f" ] || continue
    base=$(basename "$f")
    known=0
    for n in "$@"; do [ "$base" = "$n" ] && known=1; done
    [ $known = 1 ] || bad "$dir: $base left behind after a failed write"
  done
}
expect_failure() {  # NAME FILE: non-zero exit, the message names FILE and the failed write
  if [ "$rc" -eq 0 ]; then bad "$1: exit 0 although the write failed"; return; fi
  if grep -q "$2" "$T/run.log" && grep -qi "write failed" "$T/run.log"; then ok
  else bad "$1: message does not name $2 and the failed write:"; cat "$T/run.log"; fi
}

# --- csqmi map over an earlier map: 1 frame at 5 cm (0.4 MB) is the old map, 5 frames the new ---
mkdir -p "$T/map"
"$CSQMI" map --input "$FIRST" --resolution 0.05 --output "$T/map/m.csqmi" > /dev/null 2>&1 ||
  bad "csqmi map of one frame failed"
cp "$T/map/m.csqmi" "$T/old.csqmi"
limited 100 "$CSQMI" map --input "$SEQ" --resolution 0.05 --output "$T/map/m.csqmi" \
  --export-bt "$T/map/m.bt"
expect_failure "map --output over an earlier map" "m.csqmi"
cmp -s "$T/map/m.csqmi" "$T/old.csqmi" && ok || bad "the earlier map changed after a failed write"
no_leftovers "$T/map" m.csqmi

# --- csqmi explore into a directory holding a complete earlier run ---
python3 "$HERE/two_rooms_pcd.py" "$T/world.pcd"
EX=(--world "$T/world.pcd" --start 1 1.5 0.5 0 --max-time 20 --seed 3 --threads 1
    --cache "$T/cache")
"$CSQMI" explore "${EX[@]}" --out "$T/ex" > /dev/null 2>&1 || bad "uncut explore failed"
cp -r "$T/ex" "$T/ex_old"
largest=$(ls -S "$T/ex" | head -n 1)
largest_kib=$(( $(stat -c %s "$T/ex/$largest") / 1024 ))
limited $(( largest_kib / 2 )) "$CSQMI" explore "${EX[@]}" --out "$T/ex"
expect_failure "explore over an earlier run (limit below $largest)" "$largest"
# The run is deterministic: every file must still equal the earlier run's, except the two with
# wall-clock times, which must still be complete (JSON parses, CSV rows have the header's fields).
for f in "$T"/ex_old/*; do
  base=$(basename "$f")
  case "$base" in
    summary.json)
      python3 -c 'import json, sys; json.load(open(sys.argv[1]))' "$T/ex/$base" && ok ||
        bad "explore: $base incomplete" ;;
    steps.csv)
      python3 -c 'import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
sys.exit(0 if len(rows) > 1 and all(len(r) == len(rows[0]) for r in rows) else 1)' "$T/ex/$base" && ok ||
        bad "explore: $base incomplete" ;;
    *) cmp -s "$f" "$T/ex/$base" && ok || bad "explore: $base changed after a failed write" ;;
  esac
done
no_leftovers "$T/ex" $(ls "$T/ex_old")

echo "write_fail: $pass passed, $fail failed"
[ $fail -eq 0 ]
