#!/usr/bin/env bash
# The merge's stages, binaries side by side (issue "A region larger than one machine": each stage within 1.3x of
# linear). Merges the 16 shards that bench/scale/cost_curve.sh left under OUT/<km>/s1..s16, with every binary in
# turn, REPS times (alternated, so that the machine's slow minutes fall on all of them), and prints per binary and
# size the median mapper and export stage seconds (timings.json), CPU seconds and peak MB (GNU time), and whether
# the merged map equals the single run's byte for byte.
#   bash bench/scale/merge_ab.sh [--score] OUT REPS SIO_MAPPER [SIO_MAPPER ...]  (sizes: every OUT/<km> with shards)
# --score: merge with scoring (the shards' ground truth) and print the score stage too, and whether every binary's
# metrics.json equals the first binary's.
set -euo pipefail
score=0
[[ ${1-} == --score ]] && { score=1; shift; }
out=$1 reps=$2; shift 2
(($#)) || { echo "usage: merge_ab.sh [--score] OUT REPS SIO_MAPPER [SIO_MAPPER ...]" >&2; exit 2; }
kms=()
for d in "$out"/*/; do [[ -f $d/s16/road_lanes.json && -f $d/single/map.geojson ]] && kms+=("$(basename "$d")"); done
((${#kms[@]})) || { echo "merge_ab.sh: $out: no <km>/s1..s16 and single from bench/scale/cost_curve.sh" >&2; exit 1; }
IFS=$'\n' kms=($(printf '%s\n' "${kms[@]}" | sort -n)); unset IFS
log=$(mktemp)
trap 'rm -f "$log" "$log.time"; rm -rf "$out"/.merge_ab "$out"/.merge_ab_metrics' EXIT
mode=(--no-score)
((score)) && mode=()
mkdir -p "$out/.merge_ab_metrics"
for r in $(seq 1 "$reps"); do
  for km in "${kms[@]}"; do
    for i in $(seq 1 $#); do
      bin=${!i} o=$out/.merge_ab
      rm -rf "$o"
      shards=()
      for k in $(seq 1 16); do shards+=("$out/$km/s$k"); done
      /usr/bin/time -f "%U %S %M" -o "$log.time" "$bin" merge "${shards[@]}" "${mode[@]}" --out "$o" >/dev/null 2>&1
      same=0
      cmp -s "$o/map.geojson" "$out/$km/single/map.geojson" && cmp -s "$o/map.osm" "$out/$km/single/map.osm" && same=1
      if ((score)); then  # the figures: every binary's metrics.json against the first binary's
        ref=$out/.merge_ab_metrics/$km.json
        [[ -f $ref ]] || cp "$o/metrics.json" "$ref"
        cmp -s "$o/metrics.json" "$ref" || same=0
      fi
      /usr/bin/python3 - "$o/timings.json" "$log.time" "$i" "$km" "$same" >>"$log" <<'PY'
import json, sys
t = {s['stage']: s['seconds'] for s in json.load(open(sys.argv[1]))}
u, s, kb = open(sys.argv[2]).read().split()[-3:]
print(sys.argv[3], sys.argv[4], t['mapper'], t['export'], t.get('score', 0.0), float(u) + float(s), int(kb) / 1024,
      sys.argv[5])
PY
    done
  done
done
/usr/bin/python3 - "$log" "$score" "$@" <<'PY'
import sys, statistics as st, collections
rows = collections.defaultdict(list)
for line in open(sys.argv[1]):
    i, km, m, e, sc, cpu, mb, same = line.split()
    rows[(int(i), km)].append((float(m), float(e), float(sc), float(cpu), float(mb), same == '1'))
score, bins = sys.argv[2] == '1', sys.argv[3:]
same_col = 'map == single run, metrics == first binary\'s' if score else 'map == single run'
print(f"| binary | road km (OUT/<km>) | mapper stage s: median (all) | export s |{' score s: median (all) |' if score else ''}"
      f" merge CPU s | peak MB | {same_col} |")
print('| --- | --- | --- | --- |' + (' --- |' if score else '') + ' --- | --- | --- |')
for (i, km), v in sorted(rows.items(), key=lambda x: (float(x[0][1]), x[0][0])):
    med = lambda k: st.median(x[k] for x in v)
    sc = f" {med(2):.3f} ({', '.join(f'{x[2]:.3f}' for x in v)}) |" if score else ''
    print(f"| {bins[i - 1]} | {km} | {med(0):.3f} ({', '.join(f'{x[0]:.3f}' for x in v)}) | {med(1):.3f} |{sc} "
          f"{med(3):.1f} | {med(4):.0f} | {'yes' if all(x[5] for x in v) else 'NO'} |")
PY
