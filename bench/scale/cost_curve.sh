#!/usr/bin/env bash
# The cost curve (issue "A region larger than one machine", item 4): procedural towns of growing road length,
# each mapped as one run and as 16 shards + merge; wall and CPU time end to end and per stage, peak memory per
# stage (timings.json's peak_rss_mb: the process's peak so far at each stage's end) and per process.
#   bash bench/scale/cost_curve.sh BUILD OUT [--network] [--county TOWN_KM] [KM ...]
#                                                       (default KM: 10 100 300; oracle lane images; one town)
# --network: lane images from the shipped model on the Vulkan device instead of the ground truth (--oracle).
# --county TOWN_KM: each region a county of TOWN_KM towns side by side (`sio-world town --town-km`), so that every
#   size has the same make-up per km; without it each region is one grid, whose share of edge streets falls as it
#   grows (denser neighbourhoods per km: the score's TOPO sub-graphs grow with the region).
# Writes OUT/cost_curve.md (a table) and OUT/<km>/{single,s1..s16,merged,merged-ns}/timings.json (merged-ns: the
# merge without scoring, `merge --no-score`).
set -euo pipefail
build=$1 out=$2; shift 2
source_mode=(--oracle)
county=()
kms=()
while (($#)); do
  case $1 in
    --network) source_mode=() ;;
    --county) county=(--town-km "$2"); shift ;;
    *) kms+=("$1") ;;
  esac
  shift
done
((${#kms[@]})) || kms=(10 100 300)
bin=$build/tools/sio-mapper/sio-mapper world=$build/tools/sio-world/sio-world
mkdir -p "$out"
# Lane images take ~55 MB per km of road (one run + 16 shards; the 300 km oracle curve wrote ~16 GB): a full disk
# fails the shards midway ("write failed (disk full?)"), so check first for the sizes not yet measured.
need_mb=0
for km in "${kms[@]}"; do [[ -f $out/$km/merged-ns/timings.json ]] || need_mb=$(awk -v a="$need_mb" -v k="$km" 'BEGIN { printf "%d", a + 60 * k }'); done
free_mb=$(( $(df --output=avail -k "$out" | tail -1) / 1024 ))
if (( need_mb > free_mb )); then
  echo "cost_curve.sh: $out: ${free_mb} MB free, the sizes ${kms[*]} need about ${need_mb} MB" >&2
  exit 1
fi
timed() {  # timed <log> command...: GNU time's wall, user, sys seconds and peak KB appended to <log>.time
  local log=$1; shift
  /usr/bin/time -f "%e %U %S %M" -o "$log.time" "$@" >"$log" 2>&1
}
for km in "${kms[@]}"; do
  d=$out/$km
  mkdir -p "$d"
  [[ -f $d/world/roads.osm ]] || timed "$d/world.log" "$world" town --seed 3 --length-km "$km" "${county[@]}" --out "$d/world"
  args=(run "${source_mode[@]}" --osm "$d/world/roads.osm" --imagery "$d/world/imagery.tif" --ground-truth "$d/world/map.geojson")
  [[ -f $d/single/timings.json ]] || timed "$d/single.log" "$bin" "${args[@]}" --out "$d/single"
  for k in $(seq 1 16); do
    [[ -f $d/s$k/timings.json ]] || timed "$d/s$k.log" "$bin" "${args[@]}" --shard "$k/16" --out "$d/s$k"
  done
  [[ -f $d/merged/timings.json ]] || timed "$d/merged.log" "$bin" merge "$d"/s{1..16} --out "$d/merged"
  # The merge alone: scoring the merged map against the truth is evaluation, and costs more than the merge.
  [[ -f $d/merged-ns/timings.json ]] || timed "$d/merged-ns.log" "$bin" merge "$d"/s{1..16} --no-score --out "$d/merged-ns"
  cmp -s "$d/single/map.geojson" "$d/merged/map.geojson" && echo "$km km: merged map == single run" || echo "$km km: merged map DIFFERS from the single run"
done
/usr/bin/python3 - "$out" "${kms[@]}" <<'PY'
import json, sys, os
out, kms = sys.argv[1], sys.argv[2:]
def t(p):
    w, u, s, kb = open(p + '.time').read().split()[-4:]
    return float(w), float(u) + float(s), int(kb) / 1024
rows, stage_rows = [], []
for km in kms:
    d = os.path.join(out, km)
    gen = open(os.path.join(d, 'world.log')).read().split(':')[1].split('km')[0].strip() if os.path.exists(os.path.join(d, 'world.log')) else km
    road_km = float(gen)
    w, cpu, mb = t(os.path.join(d, 'single.log'))
    st = json.load(open(os.path.join(d, 'single', 'timings.json')))
    tiles = next(s['items'] for s in st if s['stage'] == 'prepare')
    shards = [t(os.path.join(d, f's{k}.log')) for k in range(1, 17)]
    mw, mcpu, mmb = t(os.path.join(d, 'merged.log'))
    nw, ncpu, nmb = t(os.path.join(d, 'merged-ns.log'))
    shard_cpu, shard_mb = sum(s[1] for s in shards), max(s[2] for s in shards)
    rows.append(f"| {road_km:.1f} | {tiles} | {w:.1f} | {cpu:.1f} | {road_km / (w / 60):.1f} | {mb:.0f} | "
                f"{shard_cpu:.1f} | {shard_mb:.0f} | {ncpu:.1f} ({100 * ncpu / (shard_cpu + ncpu):.1f} %) | {nmb:.0f} ({nmb / shard_mb:.2f}x) | "
                f"{mcpu:.1f} ({100 * mcpu / (shard_cpu + mcpu):.1f} %) | {mmb:.0f} ({mmb / shard_mb:.2f}x) |")
    stage_rows.append(f"| {road_km:.1f} | " + " | ".join(f"{s['stage']} {s['seconds']:.1f} s / {s.get('peak_rss_mb', 0):.0f} MB" for s in st) + " |")
md = ["| road km | tiles | single: wall s | CPU s | km/min | peak MB | 16 shards: CPU s | max shard peak MB | merge CPU s (share of all) | merge peak MB (vs a shard) | merge + scoring: CPU s (share) | peak MB (vs a shard) |",
      "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"] + rows + ["", "Per stage of the single run (seconds / process peak MB at the stage's end):", "", "| road km | stages |", "| --- | --- |"] + stage_rows
open(os.path.join(out, 'cost_curve.md'), 'w').write("\n".join(md) + "\n")
print("\n".join(md))
PY
