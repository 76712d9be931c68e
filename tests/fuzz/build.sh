#!/usr/bin/env bash
# Configures and builds the fuzz harnesses (clang, libFuzzer, ASan, UBSan) in BUILD (default build-fuzz).
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="${SIO_FUZZ_BUILD:-$root/build-fuzz}"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang -DSIO_FUZZ=ON >/dev/null
# The cheapest harnesses first, so a slow machine has some to run early.
ninja -C "$build" -j"${SIO_FUZZ_JOBS:-$(nproc)}" fuzz_osm_xml fuzz_osm_pbf fuzz_geojson_roads fuzz_batch_file fuzz_run_json \
  fuzz_road_lanes fuzz_config fuzz_geojson_map fuzz_lanelet2 fuzz_opendrive fuzz_apollo \
  fuzz_argoverse fuzz_aerial_lanes fuzz_image fuzz_geotiff fuzz_safetensors
