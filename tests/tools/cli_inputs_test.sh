#!/usr/bin/env bash
# sio-mapper debug and run on real inputs given as GeoJSON roads (the SpaceNet Vegas chip: GeoTIFF in EPSG:4326
# plus its road-centreline GeoJSON): the debug picture is written, `run --osm x.geojson` maps the chip with the
# shipped model, and bad GeoJSON is a one-line error naming the file, exit code 3, nothing written; so is
# --fp16-weights on a CPU device. Without the chip in ../shared/data it exits 77, which CTest reports as a skip.
bin=$1
shared=$2
source "$(dirname "$0")/cli_lib.sh"
dir=$shared/data/imagery/spacenet-vegas
roads=$dir/AOI_2_Vegas_img0_ground_truth_randomized.geojson
tif=$dir/RGB-PanSharpen_AOI_2_Vegas_img0.tif
if [[ ! -f $roads || ! -f $tif ]]; then echo "skipped: needs ../shared/data/imagery/spacenet-vegas (absent)"; exit 77; fi

# debug: the summary line counts the chip's 38 roads, the PNG is a real picture of the asked size.
out=$("$bin" debug --osm "$roads" --imagery "$tif" --max-px 400 --out "$tmp/debug.png" 2>&1); rc=$?
echo "$out"
check "debug exit 0" test $rc -eq 0
check "debug counts 38 roads" grep -q "^roads 38 (4.46 km)" <<<"$out"
check "debug PNG written" test -s "$tmp/debug.png"
check "debug PNG is 400 px wide" test "$(od -An -tu1 -j16 -N4 "$tmp/debug.png" | awk '{print $1*16777216+$2*65536+$3*256+$4}')" -eq 400

# run: GeoJSON roads go through the same pipeline as OSM (a box around the chip's centre keeps it short).
out=$("$bin" run --osm "$roads" --imagery "$tif" --bbox=-115.1699,36.2379,-115.1677,36.2397 --out "$tmp/run" 2>&1); rc=$?
echo "$out" | grep -v "ETA"
check "run exit 0" test $rc -eq 0
check "run found the roads and tiles" grep -Eq "^roads 13, tiles 120 \(0 without imagery\), lanes [1-9]" <<<"$out"
check "run wrote the map" grep -q '"FeatureCollection"' "$tmp/run/map.geojson"
check "run wrote Lanelet2" grep -q "<osm" "$tmp/run/map.osm"
check "run wrote the report" test -s "$tmp/run/report.md" -a -s "$tmp/run/overview.png"

# bad GeoJSON: one line naming the file, exit 3, no picture / no output folder.
printf '{"type":"FeatureCollection","features":[' > "$tmp/truncated.geojson"
printf '{"type":"FeatureCollection","features":[{"type":"Feature","properties":{},"geometry":{"type":"Point","coordinates":[0,0]}}]}' > "$tmp/points.geojson"
for f in truncated points; do
  out=$("$bin" debug --osm "$tmp/$f.geojson" --out "$tmp/$f.png" 2>&1); rc=$?
  check "debug $f.geojson: exit 3, one line naming the file" test $rc -eq 3 -a "$(wc -l <<<"$out")" -eq 1 -a -n "$(grep -F "$tmp/$f.geojson" <<<"$out")"
  check "debug $f.geojson: no picture" test ! -e "$tmp/$f.png"
  out=$("$bin" run --osm "$tmp/$f.geojson" --imagery "$tif" --out "$tmp/run-$f" 2>&1); rc=$?
  check "run $f.geojson: exit 3 naming the file" test $rc -eq 3 -a -n "$(grep -F "$tmp/$f.geojson" <<<"$out")"
  check "run $f.geojson: no output folder" test ! -e "$tmp/run-$f"
done
# A wrong CRS for an image with a world file: one line naming the CRS, exit 3, no output folder.
cp "$tmp/debug.png" "$tmp/plain.png"
printf '0.25\n0\n0\n-0.25\n500000\n4000000\n' > "$tmp/plain.pgw"
out=$("$bin" run --osm "$roads" --imagery "$tmp/plain.png" --imagery-crs EPSG:999999 --out "$tmp/run-crs" 2>&1); rc=$?
check "unknown --imagery-crs: exit 3, one line naming the CRS" test $rc -eq 3 -a "$(wc -l <<<"$out")" -eq 1 -a -n "$(grep -F "EPSG:999999" <<<"$out")"
check "unknown --imagery-crs: no output folder" test ! -e "$tmp/run-crs"
# --fp16-weights where the device runs the CPU kernels (lavapipe): one line, exit 3, no output folder.
if "$bin" devices 2>/dev/null | grep -Eq 'kernel variant +cpu'; then
  out=$("$bin" run --osm "$roads" --imagery "$tif" --fp16-weights --out "$tmp/run-fp16" 2>&1); rc=$?
  check "--fp16-weights on a CPU device: exit 3, one line" test $rc -eq 3 -a "$(wc -l <<<"$out")" -eq 1 -a -n "$(grep -F -- "--fp16-weights is for GPU devices" <<<"$out")"
  check "--fp16-weights on a CPU device: no output folder" test ! -e "$tmp/run-fp16"
fi
if ((fail == 0)); then echo "all GeoJSON input cases ok"; fi
exit $fail
