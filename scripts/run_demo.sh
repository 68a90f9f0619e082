#!/usr/bin/env bash
# The main job on bundled data: sets up, builds the csqmi tool (Release) and maps the bundled real
# RGB-D sequence (slambook2 living room, 5 frames). Outputs go to out/living_room/.
# The sequence's poses are in camera convention (y down), hence --image-up -y.
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS=${JOBS:-$(nproc)}
./scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > build.configure.log 2>&1 || { cat build.configure.log; exit 1; }
cmake --build build -j"$JOBS" --target csqmi
OUT=out/living_room
mkdir -p "$OUT"
./build/apps/csqmi/csqmi map \
  --input data/sequences/slambook2_living_room/pcd_stride2 \
  --resolution 0.05 --max-range 4.5 \
  --output "$OUT/map.csqmi" --export-bt "$OUT/map.bt" --export-pcd "$OUT/occupied.pcd" \
  --export-ply "$OUT/occupied.ply" --image "$OUT/topdown.png" --image-up -y --summary "$OUT/summary.json"
# CSQMI and MI reward surfaces (Charrow et al. 2015, Fig. 1) of an omnidirectional 2D laser over a
# slice of a real building map (OctoMap's geb079.bt).
SURF=out/geb079_surface
./build/apps/csqmi/csqmi info surface --map data/worlds/geb079.bt --height 0.5 \
  --sensor laser2d_omni --stride 2 --out "$SURF" 2>/dev/null
echo
echo "Reward surfaces in $SURF/: map_slice.png, csqmi.png, mi.png (heat maps) and surface.csv."
echo "Outputs in $OUT/: map.csqmi (csqmi map), map.bt (open with octovis), occupied.pcd/.ply"
echo "(pcl_viewer, MeshLab, CloudCompare), topdown.png (any image viewer), summary.json."
