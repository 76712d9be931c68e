#!/usr/bin/env bash
# How long a large merged map's viewer takes to open in headless Chromium (issue 30: <= 3 s): the largest town
# sio-world makes (50 km of road), mapped as 16 oracle shards (run --shard K/16) and merged, then the merged
# folder's index.html opened N times in a fresh browser each; the figure is the page's own "drawn" mark (ms from
# navigation to every layer on the canvas, tools/pipeline/viewer_web/viewer.js).
# usage: bench/viewer/open_time.sh [BUILD_DIR] [WORK_DIR] [LOADS]
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build}
work=${2:-$(mktemp -d)}
loads=${3:-5}
mapper=$build/tools/sio-mapper/sio-mapper
w=$work/world
[[ -f $w/world.json ]] || "$build/tools/sio-world/sio-world" town --seed 7 --length-km 50 --out "$w"
args=(--oracle --osm "$w/roads.osm" --imagery "$w/imagery.tif" --ground-truth "$w/map.geojson")
shards=()
for k in $(seq 1 16); do
  # A finished shard in WORK_DIR is reused (merge reads its road_lanes.json).
  [[ -f $work/s$k/road_lanes.json ]] || "$mapper" run "${args[@]}" --shard "$k/16" --out "$work/s$k" >/dev/null
  shards+=("$work/s$k")
done
rm -rf "$work/merged"
t0=$(date +%s.%N)
"$mapper" merge "${shards[@]}" --out "$work/merged" | grep -E "^(merged|roads)" || true
echo "merge (incl. the viewer) $(echo "$(date +%s.%N) - $t0" | bc) s"
grep -B2 '"viewer"' "$work/merged/timings.json" | tr -d '\n '; echo
du -sh "$work/merged/viewer/data.js" "$work/merged/viewer/tiles"
echo "load: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "tiles: $(find "$work/merged/viewer/tiles" -name '*.jpg' | wc -l)"
/usr/bin/python3 "$root/tests/tools/viewer_check.py" time "$work/merged" --runs "$loads"
