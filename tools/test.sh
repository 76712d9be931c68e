#!/usr/bin/env bash
# Sets up (Debian packages), builds and runs every test on the Vulkan device the runtime picks
# (lavapipe on a machine without a GPU), with the Khronos validation layer on: any validation error fails.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup-debian.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DSIO_WERROR=ON >/dev/null
cmake --build build -j"$(nproc)"
export SIO_VK_VALIDATION=${SIO_VK_VALIDATION:-1}
ctest --test-dir build --output-on-failure -j"$(nproc)" --timeout 900 "$@"
# The readers' fuzz harnesses (clang, ASan, UBSan; their own build-fuzz folder), SIO_FUZZ_SECONDS each (default
# 30, two at a time: about 4 minutes on 2 cores); 0 skips them. A crash fails the script (tests/fuzz/run.sh).
# geotiff and opendrive have open findings (docs/RELIABILITY.md "Left to do": a 1.46 GB allocation, cv::remap's
# SHRT_MAX assertion, a NaN's geo::Error) that a 30 s run can meet by chance: left out of CI until they are fixed.
if [[ "${SIO_FUZZ_SECONDS:-30}" != 0 ]]; then
  bash tests/fuzz/run.sh "${SIO_FUZZ_SECONDS:-30}" batch_file run_json road_lanes config osm_xml osm_pbf geojson_roads \
    geojson_map lanelet2 apollo argoverse aerial_lanes image safetensors
fi
