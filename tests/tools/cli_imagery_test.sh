#!/usr/bin/env bash
# Imagery that fails in the middle of a run (a GeoTIFF cut short: a full disk, a copy still under way): exit 3, one
# line naming the file, GDAL's block and the tile, no map written, the finished batches kept and run.json marked;
# once the file is whole again the same command resumes (though the file's size changed, which otherwise means
# another run) and the map equals that of a run on the whole file byte for byte.
bin=$1
source "$(dirname "$0")/cli_lib.sh"
"$bin" demo --oracle --out "$tmp/demo" >/dev/null 2>&1 || { echo "FAIL demo --oracle"; exit 1; }
w=$tmp/demo/world
mkdir -p "$tmp/img"
run() { "$bin" run --oracle --osm "$w/roads.osm" --imagery "$tmp/img/imagery.tif" --ground-truth "$w/map.geojson" --batch 4 "$@"; }
cp "$w/imagery.tif" "$tmp/img/imagery.tif"
run --out "$tmp/whole" >"$tmp/whole.log" 2>&1 || { echo "FAIL run on the whole file"; cat "$tmp/whole.log"; exit 1; }
size=$(stat -c %s "$w/imagery.tif")
# Cut so that some tiles read and a later one fails: the first batches survive.
head -c $((size * 98 / 100)) "$w/imagery.tif" >"$tmp/img/imagery.tif"
out=$(run --out "$tmp/cut" 2>&1); rc=$?
line=$(grep '^sio-mapper: ' <<<"$out")
check "cut file: exit 3" test $rc -eq 3
check "cut file: one error line" test "$(grep -c '^sio-mapper: ' <<<"$out")" -eq 1
check "cut file: names the file and the block" grep -q "imagery.tif: read failed (.*IReadBlock failed at X offset" <<<"$line"
check "cut file: names the tile" grep -Eq "at tile [0-9]+ of [0-9]+" <<<"$line"
check "cut file: no map written" test ! -e "$tmp/cut/map.geojson"
check "cut file: the progress line says stopped, not done" grep -q '^lanes: .* stopped$' <<<"$out"
check "cut file: run.json marked" grep -q imagery_read_failed "$tmp/cut/run.json"
kept=$(batches "$tmp/cut")
check "cut file: finished batches kept ($kept)" test "$kept" -gt 0
check "cut file: the error counts them" grep -q "; $kept finished batches kept in" <<<"$line"
# The same command again on the still-broken file fails the same way and keeps the folder resumable.
run --out "$tmp/cut" >/dev/null 2>&1; check "still cut: exit 3" test $? -eq 3
cp "$w/imagery.tif" "$tmp/img/imagery.tif"
out=$(run --out "$tmp/cut" 2>&1); rc=$?
check "repaired file: resumes, exit 0" test $rc -eq 0
check "repaired file: a note says why the size changed" grep -q "^note: .*resuming after the imagery failed to read" <<<"$out"
check "repaired file: kept batches reused" grep -q "lanes: resuming: $kept of" <<<"$out"
check "repaired file: same map as the whole run" cmp "$tmp/whole/map.geojson" "$tmp/cut/map.geojson"
check "repaired file: mark cleared" bash -c "! grep -q imagery_read_failed '$tmp/cut/run.json'"
# A run that never failed still refuses another imagery file of another size.
head -c $((size * 98 / 100)) "$w/imagery.tif" >"$tmp/img/imagery.tif"
expect3 "finished run, other imagery" "holds a run with other inputs" -- run --out "$tmp/whole"
if ((fail == 0)); then echo "all imagery cases ok"; fi
exit $fail
