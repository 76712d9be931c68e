#!/usr/bin/env bash
# A run killed with SIGKILL midway resumes and yields a byte-identical map; the demo prints the paper's metrics.
bin=$1
mkweights=$2
source "$(dirname "$0")/cli_lib.sh"

# The demo (a small town; no trained model needed: it falls back to ground-truth lane images when none is shipped).
out=$("$bin" demo --out "$tmp/demo" --length-km 0.4 --seed 3 2>/dev/null); rc=$?
if [[ $rc -ne 0 ]]; then echo "FAIL demo exit $rc"; echo "$out"; exit 1; fi
for key in "C_m" "A_m(0.25)" "A_m(1.00)" "A_m(1.50)" "D_v"; do
  if [[ $out != *"$key"* ]]; then echo "FAIL demo output lacks $key"; echo "$out"; fail=1; fi
done
for f in report.md overview.png am_curve.png map.geojson map.osm metrics.json; do
  [[ -s $tmp/demo/run/$f ]] || { echo "FAIL demo wrote no $f"; fail=1; }
done
# The mapper's stage counts its input points (points/s in the report), apart from reading the lane images back.
grep -q '"stage": "read lane images"' "$tmp/demo/run/timings.json" || { echo "FAIL timings.json lacks the read stage"; fail=1; }
points=$(grep -B2 '"stage": "mapper"' "$tmp/demo/run/timings.json" | sed -n 's/.*"items": \([0-9]*\).*/\1/p')
[[ ${points:-0} -gt 1000 ]] || { echo "FAIL mapper stage items (lane points) = '${points:-}'"; fail=1; }
echo "ok   demo prints the metrics and writes the report"

# Resume: a full run, and a run killed after its first batches and started again.
"$mkweights" lite 1 "$tmp/w.safetensors" || { echo "FAIL make_random_weights"; exit 1; }
world=$tmp/demo/world
args=(run --osm "$world/roads.osm" --imagery "$world/imagery.tif" --weights "$tmp/w.safetensors" --batch 2)
"$bin" "${args[@]}" --out "$tmp/full" >/dev/null 2>&1 || { echo "FAIL full run"; exit 1; }
"$bin" "${args[@]}" --out "$tmp/killed" >/dev/null 2>&1 &
pid=$!
for _ in $(seq 1 600); do
  [[ -f $tmp/killed/lanes/b000002.bin ]] && break
  kill -0 $pid 2>/dev/null || break
  sleep 0.2
done
if kill -9 $pid 2>/dev/null; then echo "ok   killed the run after $(ls "$tmp/killed/lanes" | grep -c '\.bin$') batches"; else echo "note: the run ended before it could be killed"; fi
wait $pid 2>/dev/null
[[ ! -f $tmp/killed/map.geojson ]] || echo "note: the killed run had already written its map"
"$bin" "${args[@]}" --out "$tmp/killed" >/dev/null 2>&1 || { echo "FAIL resumed run"; exit 1; }
for f in map.geojson map.osm; do
  if cmp -s "$tmp/full/$f" "$tmp/killed/$f"; then echo "ok   resumed $f is byte-identical"; else echo "FAIL resumed $f differs"; fail=1; fi
done
if ls "$tmp/killed/lanes" | grep -q '\.tmp'; then echo "FAIL a temporary file was left behind"; fail=1; fi

# A weights file of the wrong preset (a valid network for 128 px tiles): one line naming it, exit 3, nothing written.
"$mkweights" lite 1 "$tmp/w128.safetensors" 128 || { echo "FAIL make_random_weights 128"; exit 1; }
out=$("$bin" run --osm "$world/roads.osm" --imagery "$world/imagery.tif" --weights "$tmp/w128.safetensors" --out "$tmp/w128" 2>&1); rc=$?
if [[ $rc -eq 3 && $out == *"w128.safetensors: weights of preset 'lite' take 128 px tiles"* && $(wc -l <<<"$out") -eq 1 && ! -e $tmp/w128 ]]; then
  echo "ok   wrong-preset weights: one-line error, exit 3, nothing written"
else echo "FAIL wrong-preset weights: exit $rc"; echo "$out"; fail=1; fi
exit $fail
