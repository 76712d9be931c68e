#!/usr/bin/env bash
# tests/fuzz/run.sh [SECONDS] [HARNESS...]: builds the fuzz harnesses (build.sh), makes the seed corpora
# (make_corpus.sh) and runs each harness for SECONDS (default 30) with -max_total_time, SIO_FUZZ_PARALLEL (default
# 2) at a time. Fails when any harness finds a crash: an ASan/UBSan report, an escaped exception, a leak, an
# allocation over -malloc_limit_mb, a timeout; the input is kept in build-fuzz/fuzz-artifacts/HARNESS/ and the log in
# build-fuzz/fuzz-logs/HARNESS.log. The corpus (build-fuzz/corpus/HARNESS) grows from run to run.
# Reproduce a finding: build-fuzz/tests/fuzz/fuzz_HARNESS ARTIFACT.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
seconds=${1:-30}
shift || true
build="${SIO_FUZZ_BUILD:-$root/build-fuzz}"
all=(batch_file run_json road_lanes config osm_xml osm_pbf geojson_roads geojson_map lanelet2 opendrive apollo
     argoverse aerial_lanes image geotiff safetensors)
if (($# > 0)); then harnesses=("$@"); else harnesses=("${all[@]}"); fi

SIO_FUZZ_BUILD="$build" "$root/tests/fuzz/build.sh"
"$root/tests/fuzz/make_corpus.sh" "$build/corpus" >/dev/null
mkdir -p "$build/fuzz-logs"

run_one() {  # harness seconds build
  local h=$1 s=$2 b=$3
  mkdir -p "$b/fuzz-artifacts/$h"
  # -rss_limit_mb / -malloc_limit_mb: a reader that allocates what a hostile size claims is a finding, not a
  # swap storm. -timeout: an input that takes 20 s is a finding too (a claimed count looped over).
  if "$b/tests/fuzz/fuzz_$h" -max_total_time="$s" -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=20 \
       -print_final_stats=1 -artifact_prefix="$b/fuzz-artifacts/$h/" "$b/corpus/$h" >"$b/fuzz-logs/$h.log" 2>&1; then
    local execs
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$b/fuzz-logs/$h.log")
    echo "fuzz: $h: ok, ${s} s, ${execs:-?} inputs, corpus $(find "$b/corpus/$h" -type f | wc -l) files"
  else
    echo "fuzz: $h: FAILED (log: $b/fuzz-logs/$h.log; input: $(ls "$b/fuzz-artifacts/$h" | head -1))"
    grep -m3 -E "ERROR: |BUG: |runtime error:" "$b/fuzz-logs/$h.log" | sed 's/^/fuzz:   /' || true
    return 1
  fi
}
export -f run_one
printf '%s\n' "${harnesses[@]}" | xargs -P "${SIO_FUZZ_PARALLEL:-2}" -I{} bash -c 'run_one "$@"' _ {} "$seconds" "$build"
