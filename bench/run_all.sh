#!/usr/bin/env bash
# Every benchmark of the project in one run on a quiet machine, into one log: the figures of
# docs/BENCHMARKS.md come from here. usage: bench/run_all.sh [BUILD_DIR] [LOG]
set -uo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
log=${2:-$root/bench-results.log}
run() { echo "### $*" | tee -a "$log"; "$@" 2>&1 | tee -a "$log"; echo | tee -a "$log"; }
: >"$log"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2), load $(cut -d' ' -f1-3 /proc/loadavg)" | tee -a "$log"
run "$build/bench/engine/bench_gemm" --benchmark_min_time=1
run "$build/bench/engine/bench_layers" --benchmark_min_time=0.5
run "$build/bench/engine/bench_network" --preset lite --batches 1,4,8,16 --reps 3
run "$build/bench/tiling/bench_tiling" --benchmark_min_time=1
run "$build/bench/world/bench_world" --benchmark_min_time=1
run bash "$root/bench/mapper/run_side_by_side.sh" "$build"
run bash "$root/bench/peer/libtorch_vs_engine.sh" "$build"
run bash "$root/bench/viewer/open_time.sh" "$build"
