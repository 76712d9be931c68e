#!/usr/bin/env bash
# sio-mapper plan without a scheduler: a procedural town planned as 3 shards and run by the plan's run-local.sh
# (2 processes; one shard fails once midway and the runner's retry resumes it) gives the map of a single run byte
# for byte; running the plan again redoes no shard; bad plan options are one-line errors with exit code 3 (2 for
# a missing option); shards of another layout refuse to merge.
bin=$1
source "$(dirname "$0")/cli_lib.sh"
oracle_town "$bin"
w=$tmp/demo/world

out=$("$bin" plan "${args[@]}" --shards 3 --out "$tmp/plan" 2>&1); rc=$?
echo "$out"
check "plan exit 0" test $rc -eq 0
p=$tmp/plan
for f in shard.sh merge.sh array.sbatch merge.sbatch run-local.sh kubernetes.yaml kubernetes-merge.yaml plan.json; do
  check "plan wrote $f" test -s "$p/$f"
done
check "array script: 3 tasks, requeued" grep -q -- '--array=1-3$' "$p/array.sbatch"
check "Kubernetes: an Indexed Job" grep -q 'completionMode: Indexed' "$p/kubernetes.yaml"

# One shard (the first to write a batch) stops after 1 batch (exit 130) once; run-local.sh runs it again.
SIO_TEST_STOP_AFTER_BATCHES=1 SIO_TEST_STOP_ONCE=$tmp/stopped-once bash "$p/run-local.sh" 2 > "$tmp/local.out" 2>&1; rc=$?
cat "$tmp/local.out"
check "run-local.sh exit 0" test $rc -eq 0
check "one shard failed once" test -e "$tmp/stopped-once"
retried=$(grep -l "running it again" "$p"/logs/shard-*.log)
check "exactly one shard retried ($retried)" test "$(echo "$retried" | grep -c .)" -eq 1
check "the retried shard resumed its batches" grep -q "resuming: 1 of" $retried
check "merged GeoJSON equals the whole run's" cmp "$tmp/full/map.geojson" "$p/merged/map.geojson"
check "merged Lanelet2 equals the whole run's" cmp "$tmp/full/map.osm" "$p/merged/map.osm"

# Idempotent: again, every shard is finished already and the merge gives the same map.
cp "$p/merged/map.geojson" "$tmp/first.geojson"
bash "$p/run-local.sh" > "$tmp/again.out" 2>&1; rc=$?
check "second run-local.sh exit 0" test $rc -eq 0
check "second run redoes no shard" test "$(cat "$p"/logs/shard-*.log | grep -c "finished already")" -eq 3
check "second merge: same map" cmp "$tmp/first.geojson" "$p/merged/map.geojson"
out=$(bash "$p/shard.sh" 4 2>&1); rc=$?
check "shard.sh 4 of 3: exit 2 ($out)" test $rc -eq 2

# A shard that fails for good is named by the merge.
rm -rf "$p/shards/2" "$p/done/2"
out=$(bash "$p/merge.sh" 2>&1); rc=$?
check "merge without shard 2: exit 3" test $rc -eq 3
check "merge names shard 2/3" grep -q "shard(s) 2/3 missing" <<<"$out"
# Shards of another layout do not merge.
"$bin" run "${args[@]}" --shard 2/3 --shard-layout strips --out "$tmp/strip2" > /dev/null 2>&1
expect3 "other layout" "cut with --shard-layout strips" -- "$bin" merge "$p/shards/1" "$tmp/strip2" "$p/shards/3" --out "$tmp/m"

expect3 "--shards 0" "--shards 0: expected 1 .. 4096" -- "$bin" plan "${args[@]}" --shards 0 --out "$tmp/bad"
expect3 "--throttle above --shards" "--throttle 5" -- "$bin" plan "${args[@]}" --shards 3 --throttle 5 --out "$tmp/bad"
expect3 "--time 1h" "--time 1h: expected minutes" -- "$bin" plan "${args[@]}" --shards 3 --time 1h --out "$tmp/bad"
expect3 "--partition with a space" "--partition a b" -- "$bin" plan "${args[@]}" --shards 3 --partition "a b" --out "$tmp/bad"
expect3 "--retries -1" "--retries -1" -- "$bin" plan "${args[@]}" --shards 3 --retries -1 --out "$tmp/bad"
expect3 "--shard-layout grid" "--shard-layout grid: expected bisect, hilbert or strips" -- "$bin" plan "${args[@]}" --shards 3 --shard-layout grid --out "$tmp/bad"
expect3 "more shards than roads" "would hold no roads" -- "$bin" plan "${args[@]}" --shards 4000 --out "$tmp/bad"
expect3 "missing OSM" "missing.osm" -- "$bin" plan --oracle --osm "$tmp/missing.osm" --ground-truth "$w/map.geojson" --shards 3 --out "$tmp/bad"
check "bad options: nothing written" test ! -e "$tmp/bad"
expect3 "a plan of another run" "holds the plan of another run" -- "$bin" plan "${args[@]}" --stride 16 --shards 3 --out "$p"
"$bin" plan "${args[@]}" --out "$tmp/bad" > /dev/null 2>&1; rc=$?
check "missing --shards: exit 2" test $rc -eq 2
if ((fail == 0)); then echo "all plan cases ok"; fi
exit $fail
