#!/usr/bin/env bash
# The map's precision and structure beside its recall, on the demo town, the four held-out real aerial tiles
# (simulated OSM prior) and the oracle maps (town, Argoverse Pittsburgh, Lanelet2 Karlsruhe): each run once, then
# re-mapped from its saved lane images with the given mapper settings (default: fusion off, the paper's map), so
# both rows come from the same lane images. Prints one table row per map and setting.
#   bash bench/quality/clean_map.sh BUILD_DIR OUT_DIR [--mapper k=v ...]   (default: --mapper fuse_m=0)
set -euo pipefail
B=${1:?build dir}; O=${2:?output dir}; shift 2
ALT=("$@"); ((${#ALT[@]})) || ALT=(--mapper fuse_m=0)
M=$B/tools/sio-mapper/sio-mapper; W=$B/tools/sio-world/sio-world
D=$(cd "$(dirname "$0")/../../../shared/data" && pwd)
mkdir -p "$O"
row() {  # row NAME RUN_DIR
  /usr/bin/python3 - "$1" "$2/metrics.json" <<'PY'
import json, sys
name, path = sys.argv[1], sys.argv[2]
m = json.load(open(path))["map"]; p = m["precision"]["total"]
f = lambda v, k=1: "n/a" if v is None else f"{v:.{k}f}"
acc = {round(a["theta_m"], 2): a["accuracy_pct"] for a in m["accuracy"]}
g = json.load(open(path)).get("lane_graph") or {}
geo = (g.get("geo") or {}).get("f1"); topo = (g.get("topo") or {}).get("f1")
route = (g.get("routing") or {}).get("connected_share")
print(f"| {name} | {f(m['coverage_pct'])} | {f(p['edge_precision_pct'])} | {f(p['edge_f_score_pct'])} | "
      f"{f(p['length_ratio'], 3)} | {f(p['fragmentation'], 2)} | {f(p['median_constructed_length_m'])} | "
      f"{f(acc.get(1.0))} | {f(m['mean_vertex_distance_m'], 3)} | {p['constructed_lines']} | "
      f"{f(geo, 3)} | {f(topo, 3)} | {f(None if route is None else 100 * route)} |")
PY
}
# The real OSM over a held-out tile (issue "Real OpenStreetMap"): beside its simulated-prior row.
real_osm() {
  "$M" run --osm "$D/osm/miami/miami-downtown-2024.osm" --imagery "$D/aerial-lanes/sat_$1.jpg" --aerial-lanes \
       --ground-truth "$D/aerial-lanes/sat_${1}_lanes.json" --out "$O/miami_$1" >/dev/null 2>"$O/miami_$1.log" ||
    { cat "$O/miami_$1.log"; exit 1; }
  row "sat_$1, real OSM (Miami 2024)" "$O/miami_$1"
}
both() {  # both NAME RUN_ARGS...: the run with defaults, then re-mapped with ALT into a copy
  local name=$1; shift
  "$M" run "$@" --out "$O/$name" >/dev/null 2>"$O/$name.log" || { cat "$O/$name.log"; exit 1; }
  row "$name" "$O/$name"
  rm -rf "$O/$name-alt"; mkdir -p "$O/$name-alt"; cp -r "$O/$name/lanes" "$O/$name/run.json" "$O/$name-alt/"
  "$M" run "$@" "${ALT[@]}" --out "$O/$name-alt" >/dev/null 2>"$O/$name-alt.log" || { cat "$O/$name-alt.log"; exit 1; }
  row "$name (${ALT[*]})" "$O/$name-alt"
}
echo "| map | C_m % | edge precision % | edge F % | length ratio | fragmentation | median line m | A_m(1.0) % | D_v m | lines | GEO F1 | TOPO F1 | routes % |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
[[ -f $O/town/world/world.json ]] || "$M" demo --out "$O/town" >/dev/null 2>&1
T=$O/town/world
both demo --osm "$T/roads.osm" --imagery "$T/imagery.tif" --ground-truth "$T/map.geojson"
for n in 1 7 13 19; do
  [[ -f $O/sat_$n.osm ]] || "$W" osm-prior --lanes "$D/aerial-lanes/sat_${n}_lanes.json" --out "$O/sat_$n.osm" >/dev/null
  both "sat_$n" --osm "$O/sat_$n.osm" --imagery "$D/aerial-lanes/sat_$n.jpg" --aerial-lanes \
       --ground-truth "$D/aerial-lanes/sat_${n}_lanes.json"
done
for n in 19 20 21; do real_osm $n; done
both oracle-town --oracle --osm "$T/roads.osm" --ground-truth "$T/map.geojson"
PIT=$D/hdmaps/argoverse2/log_map_archive_7fab2350-7eaf-3b7e-a39d-6937a4c1bede____PIT_city_47896.json
KA=$D/hdmaps/lanelet2-karlsruhe/mapping_example.osm
[[ -f $O/pit.osm ]] || "$W" osm-prior --map "$PIT" --out "$O/pit.osm" >/dev/null
[[ -f $O/ka.osm ]] || "$W" osm-prior --map "$KA" --out "$O/ka.osm" >/dev/null
both oracle-pittsburgh --oracle --osm "$O/pit.osm" --ground-truth "$PIT"
both oracle-karlsruhe --oracle --osm "$O/ka.osm" --ground-truth "$KA"
