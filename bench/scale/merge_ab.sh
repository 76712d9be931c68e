#!/usr/bin/env bash
# The merge's stages, binaries side by side (issue "A region larger than one machine": each stage within 1.3x of
# linear). Merges the 16 shards that bench/scale/cost_curve.sh left under OUT/<km>/s1..s16, with every binary in
# turn, REPS times (alternated, so that the machine's slow minutes fall on all of them), and prints per binary and
# size the median mapper and export stage seconds (timings.json), CPU seconds and peak MB (GNU time), and whether
# the merged map equals the single run's byte for byte.
#   bash bench/scale/merge_ab.sh OUT REPS SIO_MAPPER [SIO_MAPPER ...]      (sizes: every OUT/<km> with shards)
set -euo pipefail
out=$1 reps=$2; shift 2
(($#)) || { echo "usage: merge_ab.sh OUT REPS SIO_MAPPER [SIO_MAPPER ...]" >&2; exit 2; }
kms=()
for d in "$out"/*/; do [[ -f $d/s16/road_lanes.json && -f $d/single/map.geojson ]] && kms+=("$(basename "$d")"); done
((${#kms[@]})) || { echo "merge_ab.sh: $out: no <km>/s1..s16 and single from bench/scale/cost_curve.sh" >&2; exit 1; }
IFS=$'\n' kms=($(printf '%s\n' "${kms[@]}" | sort -n)); unset IFS
log=$(mktemp)
trap 'rm -f "$log"; rm -rf "$out"/.merge_ab' EXIT
for r in $(seq 1 "$reps"); do
  for km in "${kms[@]}"; do
    for i in $(seq 1 $#); do
      bin=${!i} o=$out/.merge_ab
      rm -rf "$o"
      shards=()
      for k in $(seq 1 16); do shards+=("$out/$km/s$k"); done
      /usr/bin/time -f "%U %S %M" -o "$log.time" "$bin" merge "${shards[@]}" --no-score --out "$o" >/dev/null 2>&1
      same=0
      cmp -s "$o/map.geojson" "$out/$km/single/map.geojson" && cmp -s "$o/map.osm" "$out/$km/single/map.osm" && same=1
      /usr/bin/python3 - "$o/timings.json" "$log.time" "$i" "$km" "$same" >>"$log" <<'PY'
import json, sys
t = {s['stage']: s['seconds'] for s in json.load(open(sys.argv[1]))}
u, s, kb = open(sys.argv[2]).read().split()[-3:]
print(sys.argv[3], sys.argv[4], t['mapper'], t['export'], float(u) + float(s), int(kb) / 1024, sys.argv[5])
PY
    done
  done
done
/usr/bin/python3 - "$log" "$@" <<'PY'
import sys, statistics as st, collections
rows = collections.defaultdict(list)
for line in open(sys.argv[1]):
    i, km, m, e, cpu, mb, same = line.split()
    rows[(int(i), km)].append((float(m), float(e), float(cpu), float(mb), same == '1'))
bins = sys.argv[2:]
print('| binary | road km (OUT/<km>) | mapper stage s: median (all) | export s | merge CPU s | peak MB | map == single run |')
print('| --- | --- | --- | --- | --- | --- | --- |')
for (i, km), v in sorted(rows.items(), key=lambda x: (float(x[0][1]), x[0][0])):
    med = lambda k: st.median(x[k] for x in v)
    print(f"| {bins[i - 1]} | {km} | {med(0):.3f} ({', '.join(f'{x[0]:.3f}' for x in v)}) | {med(1):.3f} | {med(2):.1f} | "
          f"{med(3):.0f} | {'yes' if all(x[4] for x in v) else 'NO'} |")
PY
