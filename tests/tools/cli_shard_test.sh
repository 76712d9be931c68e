#!/usr/bin/env bash
# Shards: a procedural town mapped as one run and as 3 shards (run --shard K/3) merged (sio-mapper merge) gives
# the same map byte for byte (lanes joined across the shard borders); merges of incomplete or mixed shard sets
# and bad --shard values are one-line errors with exit code 3.
bin=$1
source "$(dirname "$0")/cli_lib.sh"
oracle_town "$bin"
for k in 1 2 3; do
  out=$("$bin" run "${args[@]}" --shard $k/3 --out "$tmp/s$k" 2>&1); rc=$?
  check "shard $k/3" test $rc -eq 0
  echo "$out" | grep "^roads"
done
out=$("$bin" merge "$tmp/s3" "$tmp/s1" "$tmp/s2" --out "$tmp/merged" 2>&1); rc=$?
echo "$out" | grep "^merged"
check "merge exit 0" test $rc -eq 0
check "merged GeoJSON equals the whole run's" cmp "$tmp/full/map.geojson" "$tmp/merged/map.geojson"
check "merged Lanelet2 equals the whole run's" cmp "$tmp/full/map.osm" "$tmp/merged/map.osm"
check "merged metrics" grep -q coverage_pct "$tmp/merged/metrics.json"
# A shard is not scored against the whole region's truth: the merge is.
check "shards not scored" test ! -e "$tmp/s1/metrics.json"
check "a shard's report says where it is scored" grep -q "A shard is scored in the merge" "$tmp/s1/report.md"
# --no-score: the same map, no metrics (an oracle merge needs its truth for nothing else).
out=$("$bin" merge "$tmp/s1" "$tmp/s2" "$tmp/s3" --no-score --out "$tmp/merged-ns" 2>&1); rc=$?
check "merge --no-score exit 0" test $rc -eq 0
check "merge --no-score: the same map" cmp "$tmp/merged/map.geojson" "$tmp/merged-ns/map.geojson"
check "merge --no-score: no metrics" test ! -e "$tmp/merged-ns/metrics.json"
check "merge --no-score: no score stage" bash -c "! grep -q '\"score\"' '$tmp/merged-ns/timings.json'"
check "merge: a score stage" grep -q '"score"' "$tmp/merged/timings.json"
# A shard folder that a run holds (its run.lock flocked: here by flock(1)) is refused until the run ends.
flock -o "$tmp/s2/run.lock" sleep 60 &
holder=$!
for _ in $(seq 1 200); do flock -n "$tmp/s2/run.lock" true || break; sleep 0.05; done
expect3 "shard still running" "another sio-mapper run is using this folder" -- "$bin" merge "$tmp/s1" "$tmp/s2" "$tmp/s3" --out "$tmp/m-locked"
pkill -P $holder sleep 2>/dev/null; kill $holder 2>/dev/null; wait $holder 2>/dev/null
check "merge after the shard's run ended" "$bin" merge "$tmp/s1" "$tmp/s2" "$tmp/s3" --no-score --out "$tmp/m-unlocked"
# The shards' lanes before joining outnumber the map's lanes: lanes were joined across shard borders.
n_shard=$(cat "$tmp"/s?/road_lanes.json | grep -o '"road_ids"' | wc -l)
n_map=$(grep -o '"type": *"Feature"' "$tmp/merged/map.geojson" | wc -l)
check "lanes joined across shards ($n_shard pieces -> $n_map lanes)" test "$n_shard" -gt "$n_map" -a "$n_map" -gt 0

expect3 "missing shard" "shard(s) 2/3 missing" -- "$bin" merge "$tmp/s1" "$tmp/s3" --out "$tmp/m2"
check "missing shard: nothing written" test ! -e "$tmp/m2"
expect3 "shard twice" "given twice" -- "$bin" merge "$tmp/s1" "$tmp/s1" "$tmp/s2" --out "$tmp/m3"
expect3 "not a shard" "not a shard run" -- "$bin" merge "$tmp/full" "$tmp/s2" --out "$tmp/m4"
expect3 "not a run folder" "no run.json" -- "$bin" merge "$tmp" --out "$tmp/m5"
"$bin" run "${args[@]}" --stride 16 --shard 2/3 --out "$tmp/other2" > /dev/null 2>&1
expect3 "shard of another run" "a shard of another run" -- "$bin" merge "$tmp/s1" "$tmp/other2" "$tmp/s3" --out "$tmp/m6"
for bad in 0/3 4/3 3 a/b 1/0; do
  expect3 "--shard $bad" "--shard $bad: expected K/N" -- "$bin" run "${args[@]}" --shard $bad --out "$tmp/bad"
done
check "bad --shard: nothing written" test ! -e "$tmp/bad"
if ((fail == 0)); then echo "all shard cases ok"; fi
exit $fail
