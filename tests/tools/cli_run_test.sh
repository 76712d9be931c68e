#!/usr/bin/env bash
# sio-mapper run / eval with bad input: each case is a one-line error naming what and where, exit code 3, and
# nothing left behind in the output folder. Without ../shared/data it exits 77, which CTest reports as a skip.
bin=$1
shared=$2
source "$(dirname "$0")/cli_lib.sh"
expect() {  # expect <name> <want-rc> <want-substring> -- command...
  local name=$1 want_rc=$2 want=$3; shift 4
  local out rc
  out=$("$@" 2>&1); rc=$?
  if [[ $rc -ne $want_rc ]]; then echo "FAIL $name: exit $rc, want $want_rc"; echo "$out"; fail=1; return; fi
  if [[ -n $want && $out != *"$want"* ]]; then echo "FAIL $name: output lacks '$want'"; echo "$out"; fail=1; return; fi
  echo "ok   $name"
}
gone() {  # gone <name> <path>: the failed run left nothing behind
  if [[ -e $2 ]]; then echo "FAIL $1: left $2 behind"; ls -la "$2"; fail=1; else echo "ok   $1 (nothing written)"; fi
}
osm=$shared/data/osm/munich/munich.osm
gt=$shared/data/hdmaps/lanelet2-karlsruhe/mapping_example.osm
tif=$shared/data/imagery/denver-15cm/201404_13SED190110_201404_0x1500m_CL_1.tif
if [[ ! -f $osm || ! -f $gt || ! -f $tif ]]; then echo "skipped: needs ../shared/data (absent)"; exit 77; fi
printf 'not a weights file' > "$tmp/bad.safetensors"
printf '<osm version="0.6"><node id="1" lat="1" lon="1"/></osm>' > "$tmp/noroads.osm"
head -c 300 "$osm" > "$tmp/truncated.osm"

expect "missing OSM" 3 "/nonexistent.osm" -- "$bin" run --osm /nonexistent.osm --imagery "$tif" --weights "$tmp/bad.safetensors" --out "$tmp/o1"
gone "missing OSM" "$tmp/o1"
expect "truncated OSM" 3 "truncated.osm" -- "$bin" run --osm "$tmp/truncated.osm" --imagery "$tif" --weights "$tmp/bad.safetensors" --out "$tmp/o2"
gone "truncated OSM" "$tmp/o2"
expect "no roads" 3 "noroads.osm" -- "$bin" run --osm "$tmp/noroads.osm" --imagery "$tif" --weights "$tmp/bad.safetensors" --out "$tmp/o3"
expect "empty region (bbox)" 3 "" -- "$bin" run --osm "$osm" --bbox 0,0,0.001,0.001 --imagery "$tif" --weights "$tmp/bad.safetensors" --out "$tmp/o4"
gone "empty region" "$tmp/o4"
expect "missing imagery" 3 "/nonexistent.tif" -- "$bin" run --osm "$osm" --imagery /nonexistent.tif --weights "$tmp/bad.safetensors" --out "$tmp/o5"
expect "imagery off the region" 3 "does not cover the OSM region" -- "$bin" run --osm "$osm" --imagery "$tif" --weights "$tmp/bad.safetensors" --out "$tmp/o6"
gone "imagery off the region" "$tmp/o6"
expect "bad weights" 3 "bad.safetensors" -- "$bin" run --osm "$osm" --oracle --ground-truth "$gt" --weights "$tmp/bad.safetensors" --out "$tmp/o7" --imagery "$tmp/bad.safetensors"
expect "unwritable output" 3 "cannot create the output folder" -- "$bin" run --osm "$osm" --oracle --ground-truth "$gt" --out /proc/sio-no-such/out
expect "oracle without truth" 3 "--oracle needs --ground-truth" -- "$bin" run --osm "$osm" --oracle --out "$tmp/o8"
gone "oracle without truth" "$tmp/o8"
expect "bad bbox" 3 "--bbox" -- "$bin" run --osm "$osm" --bbox 1,1,0,0 --oracle --ground-truth "$gt" --out "$tmp/o9"
expect "unknown mapper key" 3 "--mapper nonsense=1: unknown key" -- "$bin" run --osm "$osm" --oracle --ground-truth "$gt" --mapper nonsense=1 --out "$tmp/o11"
gone "unknown mapper key" "$tmp/o11"
expect "bad mapper value" 3 "--mapper cluster_eps_m=abc: expected key=value" -- "$bin" run --osm "$osm" --oracle --ground-truth "$gt" --mapper cluster_eps_m=abc --out "$tmp/o12"
expect "non-integer minPts" 3 "cluster_min_pts=2.5: unknown key, or not an integer" -- "$bin" run --osm "$osm" --oracle --ground-truth "$gt" --mapper cluster_min_pts=2.5 --out "$tmp/o13"
expect "minPts beyond an int" 3 "cluster_min_pts=1e300: unknown key, or not an integer in range" -- "$bin" run --osm "$osm" --oracle --ground-truth "$gt" --mapper cluster_min_pts=1e300 --out "$tmp/o16"
expect "mapper setting out of range" 3 "--mapper: MapperConfig: fuse_step_m = 1e-09 is outside [0.01, 100]" -- "$bin" run --osm "$osm" --oracle --ground-truth "$gt" --mapper fuse_step_m=1e-9 --out "$tmp/o17"
gone "mapper setting out of range" "$tmp/o17"
expect "unknown lanelet key" 3 "--lanelet nonsense=1: unknown key" -- "$bin" run --osm "$osm" --oracle --ground-truth "$gt" --lanelet nonsense=1 --out "$tmp/o14"
gone "unknown lanelet key" "$tmp/o14"
expect "lanelet config refused" 3 "--lanelet: build_lanelets: max_lane_width_m must be >= min_lane_width_m" -- "$bin" run --osm "$osm" --oracle --ground-truth "$gt" --lanelet max_lane_width_m=1 --out "$tmp/o15"
gone "lanelet config refused" "$tmp/o15"
expect "eval missing truth" 3 "/nonexistent.geojson" -- "$bin" eval "$gt" /nonexistent.geojson
expect "eval unknown format" 3 "unknown HD map format" -- "$bin" eval "$gt" "$tmp/bad.safetensors"
lines=$("$bin" run --osm /nonexistent.osm --imagery "$tif" --weights w --out "$tmp/o10" 2>&1 | wc -l)
if [[ $lines -ne 1 ]]; then echo "FAIL missing-OSM message is $lines lines"; fail=1; else echo "ok   one-line error"; fi
if ((fail == 0)); then echo "all bad-input cases ok"; fi
exit $fail
