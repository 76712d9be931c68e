#!/usr/bin/env bash
# A run folder heals: a batch file truncated, emptied, with a flipped byte, replaced by another file or deleted is
# recomputed with a one-line note (not refused), and the map equals the one of an untouched run byte for byte; a
# version-1 batch file (no checksum) is still read; a killed writer's temporary file is swept away. Two runs on one
# folder: the second is refused with one line naming the first (pid, host), exit 3, and computes nothing. A damaged
# run.json, or a folder of another run, is refused (exit 3) and left as it was.
bin=$1
source "$(dirname "$0")/cli_lib.sh"
"$bin" demo --oracle --out "$tmp/demo" >/dev/null 2>&1 || { echo "FAIL demo --oracle"; exit 1; }
w=$tmp/demo/world
args=(run --oracle --osm "$w/roads.osm" --imagery "$w/imagery.tif" --ground-truth "$w/map.geojson" --batch 2)
"$bin" "${args[@]}" --out "$tmp/full" >"$tmp/full.log" 2>&1 || { echo "FAIL untouched run"; cat "$tmp/full.log"; exit 1; }
check "untouched run mapped lanes" grep -Eq '^roads .*, lanes [1-9]' "$tmp/full.log"
nb=$(batches "$tmp/full")
if ((nb < 5)); then echo "FAIL the untouched run has $nb batches, too few for the cases"; exit 1; fi
echo "ok   untouched run: $nb batches"
b1=lanes/b000001.bin b2=lanes/b000002.bin b3=lanes/b000003.bin

# heal <name> <batch> <reason|""> <damage command...>: a copy of the finished folder without its map, damaged,
# run again: exit 0, one note naming the batch and the reason ("" = no note), the batch rewritten as the untouched
# run's, the same map byte for byte, and a second run without any note.
heal() {
  local name=$1 batch=$2 reason=$3; shift 3
  local d=$tmp/heal-$name out rc notes
  cp -r "$tmp/full" "$d"
  rm -f "$d/map.geojson" "$d/map.osm" "$d/lanes.geojson"
  (cd "$d" && "$@") || { echo "FAIL $name: the damage command failed"; fail=1; return; }
  out=$("$bin" "${args[@]}" --out "$d" 2>&1); rc=$?
  notes=$(grep '^note: ' <<<"$out")
  if [[ $rc -ne 0 ]]; then echo "FAIL $name: exit $rc"; echo "$out"; fail=1; return; fi
  if [[ -z $reason ]]; then
    check "$name: no note" test -z "$notes"
  else
    check "$name: one note naming $batch ($reason)" test "$(grep -c . <<<"$notes")" -eq 1 -a \
      -n "$(grep -F "$d/$batch: $reason" <<<"$notes" | grep -F "recomputing the batch")"
    [[ -n $notes ]] && echo "     $notes"
  fi
  [[ -z $reason ]] || check "$name: $batch is the untouched run's again" cmp -s "$tmp/full/$batch" "$d/$batch"
  check "$name: map.geojson equals the untouched run's" cmp -s "$tmp/full/map.geojson" "$d/map.geojson"
  check "$name: map.osm equals the untouched run's" cmp -s "$tmp/full/map.osm" "$d/map.osm"
  check "$name: lanes.geojson equals the untouched run's" cmp -s "$tmp/full/lanes.geojson" "$d/lanes.geojson"
  out=$("$bin" "${args[@]}" --out "$d" 2>&1); rc=$?
  check "$name: healed, the next run has no note" test $rc -eq 0 -a -z "$(grep '^note: ' <<<"$out")"
}
size() { stat -c %s "$tmp/full/$1"; }
heal truncated "$b2" "truncated" truncate -s $(($(size $b2) / 2)) "$b2"
heal short-by-one "$b2" "truncated" truncate -s $(($(size $b2) - 1)) "$b2"
heal empty "$b2" "empty file" truncate -s 0 "$b2"
heal flipped-lane-image "$b1" "checksum mismatch" flip_byte "$b1" $(($(size $b1) / 3))
heal flipped-tile-index "$b1" "tile 0 has index" flip_byte "$b1" 8
heal flipped-checksum "$b3" "checksum mismatch" flip_byte "$b3" $(($(size $b3) - 1))
heal not-a-batch "$b2" "not a lane-image batch file" sh -c "echo hello > $b2"
heal other-batch "$b2" "tile 0 has index" cp "$b3" "$b2"
heal deleted "$b1" "missing (later batches exist)" rm "$b1"
# Version 1 (magic SIOL, no checksum) is the same bytes less the CRC: read as it is.
heal version-1 "$b2" "" sh -c "{ printf SIOL; tail -c +5 $b2 | head -c -4; } > v1 && mv v1 $b2 && cp $b2 ../v1.bin"
check "version-1 file kept as it was" cmp -s "$tmp/v1.bin" "$tmp/heal-version-1/$b2"
# A writer killed between writing and renaming leaves NAME.tmp.PID: swept away by the next run.
heal stale-temporary "$b2" "" sh -c "head -c 1000 $b2 > $b2.tmp.99999 && echo '{' > run.json.tmp.99999"
check "stale temporaries removed" test ! -e "$tmp/heal-stale-temporary/$b2.tmp.99999" -a ! -e "$tmp/heal-stale-temporary/run.json.tmp.99999"

# The manifest is not a cache: it says whose batches these are. Damaged or another run's, the folder is refused
# (one line, exit 3) and left as it was.
d=$tmp/bad-manifest
cp -r "$tmp/full" "$d"
head -c 20 "$tmp/full/run.json" > "$d/run.json"
expect3 "truncated run.json refused" "$d/run.json: unreadable run manifest" -- "$bin" "${args[@]}" --out "$d"
check "truncated run.json: the folder left as it was" test "$(batches "$d")" -eq "$nb" -a "$(head -c 20 "$tmp/full/run.json")" = "$(cat "$d/run.json")"
expect3 "another run's folder refused" "holds a run with other inputs or settings" -- "$bin" "${args[@]}" --stride 16 --out "$tmp/full"

# The lock: a run that stopped itself after one batch (SIO_TEST_PAUSE_AFTER_BATCHES) holds the folder.
SIO_TEST_PAUSE_AFTER_BATCHES=1 "$bin" "${args[@]}" --out "$tmp/locked" >"$tmp/locked.log" 2>&1 &
pid=$!
bg_pids+=("$pid")
if ! wait_stopped "$pid"; then echo "FAIL the first run did not stop after one batch"; cat "$tmp/locked.log"; exit 1; fi
out=$("$bin" "${args[@]}" --out "$tmp/locked" 2>&1); rc=$?
echo "     $out"
check "second run refused: exit 3" test $rc -eq 3
check "second run refused: one line" test "$(wc -l <<<"$out")" -eq 1
check "second run refused: names the holder" grep -qF "$tmp/locked: another sio-mapper run is using this folder (pid $pid on $(uname -n))" <<<"$out"
check "second run computed nothing" test "$(batches "$tmp/locked")" -eq 1
kill -CONT "$pid"
wait "$pid"; rc=$?
check "first run completes after the refusal: exit 0" test $rc -eq 0
check "first run's map equals the untouched run's" cmp -s "$tmp/full/map.geojson" "$tmp/locked/map.geojson"
# Its lock file stays, naming a process that is gone: it locks nothing.
check "lock file left naming the finished run" grep -qF "pid $pid on" "$tmp/locked/run.lock"
"$bin" "${args[@]}" --out "$tmp/locked" >/dev/null 2>&1; check "a finished run's lock file does not block" test $? -eq 0
if ((fail == 0)); then echo "all heal and lock cases ok"; fi
exit $fail
