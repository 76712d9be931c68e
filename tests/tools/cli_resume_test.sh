#!/usr/bin/env bash
# A run interrupted, or killed with SIGKILL, after K batches resumes: it keeps those batches and yields a
# byte-identical map; the demo prints the paper's metrics.
bin=$1
mkweights=$2
source "$(dirname "$0")/cli_lib.sh"

# The demo (a small town; no trained model needed: it falls back to ground-truth lane images when none is shipped).
out=$("$bin" demo --out "$tmp/demo" --length-km 0.4 --seed 3 2>/dev/null); rc=$?
if [[ $rc -ne 0 ]]; then echo "FAIL demo exit $rc"; echo "$out"; exit 1; fi
for key in "C_m" "A_m(0.25)" "A_m(1.00)" "A_m(1.50)" "D_v"; do
  if [[ $out != *"$key"* ]]; then echo "FAIL demo output lacks $key"; echo "$out"; fail=1; fi
done
for f in report.md overview.png am_curve.png map.geojson map.osm lanes.geojson metrics.json; do
  [[ -s $tmp/demo/run/$f ]] || { echo "FAIL demo wrote no $f"; fail=1; }
done
# The mapper's stage counts its input points (points/s in the report), apart from reading the lane images back.
grep -q '"stage": "lane images"' "$tmp/demo/run/timings.json" || { echo "FAIL timings.json lacks the lane-image stage"; fail=1; }
# The mapper's record, whatever the order of its keys: the object holding "stage": "mapper", flattened.
points=$(tr -d ' \n' <"$tmp/demo/run/timings.json" | grep -o '{[^}]*"stage":"mapper"[^}]*}' | sed -n 's/.*"items":\([0-9]*\).*/\1/p')
[[ ${points:-0} -gt 1000 ]] || { echo "FAIL mapper stage items (lane points) = '${points:-}'"; fail=1; }
# The Lanelet2 export is routable: lanelet relations, and the lane graph lists successors.
lanelets=$(grep -c "<tag k='type' v='lanelet' />" "$tmp/demo/run/map.osm")
[[ ${lanelets:-0} -gt 10 ]] || { echo "FAIL map.osm holds ${lanelets:-0} lanelets"; fail=1; }
grep -q '"successors":\[[0-9]' "$tmp/demo/run/lanes.geojson" || { echo "FAIL lanes.geojson lists no successor"; fail=1; }
# The report and run.json say what the lanelet builder made (road and junction lanelets, U-turns, data edges).
grep -Eq '^\| lanelets \| [0-9]+ .*: [1-9][0-9]* on roads, [1-9][0-9]* in junctions' "$tmp/demo/run/report.md" ||
  { echo "FAIL report.md does not count road and junction lanelets"; fail=1; }
grep -q '"junction_lanelets"' "$tmp/demo/run/run.json" || { echo "FAIL run.json lacks lanelet_stats"; fail=1; }
# metrics.json names every true lane no lanelet matches (true_lanes - matched_lanes of them) and every true successor
# pair no lanelet route reproduces (true_pairs - pairs_found), the report lists them.
/usr/bin/python3 - "$tmp/demo/run/metrics.json" <<'PY' || fail=1
import json, sys
l = json.load(open(sys.argv[1]))["lanelets"]
n = len(l["unmatched_true_lanes"])
if n != l["true_lanes"] - l["matched_lanes"] or any("source_id" not in e for e in l["unmatched_true_lanes"]):
    sys.exit(f"FAIL metrics.json lists {n} unmatched true lanes for {l['true_lanes']} - {l['matched_lanes']}")
k = len(l["missing_successor_pairs"])
if k != l["true_pairs"] - l["pairs_found"] or any("to_source_id" not in e for e in l["missing_successor_pairs"]):
    sys.exit(f"FAIL metrics.json lists {k} missing successor pairs for {l['true_pairs']} - {l['pairs_found']}")
PY
if grep -q '"unmatched_true_lanes": \[$' "$tmp/demo/run/metrics.json"; then
  grep -q '^True lanes without a lanelet ([1-9]' "$tmp/demo/run/report.md" || { echo "FAIL report.md lists no unmatched true lane"; fail=1; }
fi
echo "ok   demo prints the metrics and writes the report"

# Resume, at a point the test chooses (not a race with the run): a full run; a run stopped as if interrupted after
# K batches (SIO_TEST_STOP_AFTER_BATCHES) and started again; a run that stops itself after K batches
# (SIO_TEST_PAUSE_AFTER_BATCHES), killed there with SIGKILL, and started again. Each resume must keep the batches
# found (not recompute them), compute the rest, and map byte for byte what the full run mapped.
"$mkweights" lite 1 "$tmp/w.safetensors" || { echo "FAIL make_random_weights"; exit 1; }
world=$tmp/demo/world
args=(run --osm "$world/roads.osm" --imagery "$world/imagery.tif" --weights "$tmp/w.safetensors" --batch 2)
"$bin" "${args[@]}" --out "$tmp/full" >"$tmp/full.log" 2>&1 || { echo "FAIL full run"; cat "$tmp/full.log"; exit 1; }
nb=$(batches "$tmp/full")
if ((nb < 5)); then echo "FAIL the full run has $nb batches, too few to stop it midway"; exit 1; fi
echo "ok   full run: $nb batches"
# A map without lanes would equal any other: the comparisons below need lanes to mean something.
check "full run mapped lanes" grep -Eq '^roads .*, lanes [1-9]' "$tmp/full.log" || cat "$tmp/full.log"
# resumed <name> <dir> <K>: the run left K batches and no map; run again, it must resume and match the full run.
resumed() {
  local name=$1 d=$2 k=$3 out rc kept
  check "$name: kept exactly $k of $nb batches" test "$(batches "$d")" -eq "$k"
  check "$name: wrote no map" test ! -e "$d/map.geojson"
  kept=$(stat -c '%n %i %Y' "$d"/lanes/b*.bin)
  out=$("$bin" "${args[@]}" --out "$d" 2>&1); rc=$?
  check "$name: resumed run exit 0" test $rc -eq 0 || echo "$out"
  check "$name: resumed run says it resumes" grep -qF "lanes: resuming: $k of $nb batches kept" <<<"$out"
  check "$name: the kept batches were read, not recomputed" test "$(stat -c '%n %i %Y' $(cut -d' ' -f1 <<<"$kept"))" = "$kept"
  check "$name: all $nb batches there" test "$(batches "$d")" -eq "$nb"
  for f in map.geojson map.osm lanes.geojson; do
    check "$name: resumed $f is byte-identical" cmp -s "$tmp/full/$f" "$d/$f"
  done
  check "$name: no temporary file left behind" test -z "$(find "$d" -name '*.tmp.*')"
}
k=2
out=$(SIO_TEST_STOP_AFTER_BATCHES=$k "$bin" "${args[@]}" --out "$tmp/stopped" 2>&1); rc=$?
check "stopped after $k batches: exit 130 (interrupted)" test $rc -eq 130 || echo "$out"
check "stopped after $k batches: says how to resume" grep -q "run the same command to resume" <<<"$out"
resumed "stopped" "$tmp/stopped" $k
k=3
SIO_TEST_PAUSE_AFTER_BATCHES=$k "$bin" "${args[@]}" --out "$tmp/killed" >"$tmp/killed.log" 2>&1 &
pid=$!
bg_pids+=("$pid")
if wait_stopped "$pid"; then
  kill -9 "$pid"; wait "$pid" 2>/dev/null
  echo "ok   killed the run (SIGKILL) after $k batches"
  resumed "killed" "$tmp/killed" $k
else
  echo "FAIL the run did not stop itself after $k batches"; cat "$tmp/killed.log"; fail=1
fi

# A weights file of the wrong preset (a valid network for 128 px tiles): one line naming it, exit 3, nothing written.
"$mkweights" lite 1 "$tmp/w128.safetensors" 128 || { echo "FAIL make_random_weights 128"; exit 1; }
out=$("$bin" run --osm "$world/roads.osm" --imagery "$world/imagery.tif" --weights "$tmp/w128.safetensors" --out "$tmp/w128" 2>&1); rc=$?
if [[ $rc -eq 3 && $out == *"w128.safetensors: weights of preset 'lite' take 128 px tiles"* && $(wc -l <<<"$out") -eq 1 && ! -e $tmp/w128 ]]; then
  echo "ok   wrong-preset weights: one-line error, exit 3, nothing written"
else echo "FAIL wrong-preset weights: exit $rc"; echo "$out"; fail=1; fi
exit $fail
