#!/usr/bin/env bash
# The peer comparison of issue 6: the same SIO-Net weights and batch, inference timed in LibTorch on the CPU
# (the thing a user would otherwise pick; both its plain formulation and the trainer's fast one) and in the
# engine on the Vulkan device (lavapipe here), one after the other in one run. Prints a table with tiles/s
# and the ratios. usage: bench/peer/libtorch_vs_engine.sh [BUILD_DIR] [WEIGHTS] [BATCH]
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build}
weights=${2:-$root/models/sio-lite.safetensors}
batch=${3:-8}
train=$build/tools/train/sio-train
mapper=$build/tools/sio-mapper/sio-mapper
for f in "$train" "$mapper" "$weights"; do [[ -e $f ]] || { echo "libtorch_vs_engine: $f is missing" >&2; exit 2; }; done
tps() { sed -n 's/.*(\([0-9.]*\) tiles\/s).*/\1/p'; }
echo "machine: $(nproc) cores,$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2), load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "weights: $weights, batch $batch"
plain=$("$train" bench --weights "$weights" --forward-only --batch "$batch" --steps 7 --warmup 2 --attention matmul --linear matmul | tps)
fast=$("$train" bench --weights "$weights" --forward-only --batch "$batch" --steps 7 --warmup 2 | tps)
json=$(mktemp)
trap 'rm -f "$json"' EXIT
"$mapper" bench --weights "$weights" --batches "$batch" --reps 7 --json "$json" >/dev/null
engine=$(/usr/bin/python3 -c "import json,sys; print('%.2f' % json.load(open(sys.argv[1]))['batches'][0]['tiles_per_s'])" "$json" 2>/dev/null ||
         sed -n 's/.*"tiles_per_s": *\([0-9.]*\).*/\1/p' "$json" | head -1)
device=$("$mapper" devices 2>/dev/null | sed -n 's/^chosen: [0-9]*: //p' | head -1)
printf '| runtime | tiles/s (median) | engine / this |\n| --- | --- | --- |\n'
printf '| LibTorch 1.13 CPU, plain (nn.Linear, matmul attention) | %s | %.2fx |\n' "$plain" "$(awk -v a="$engine" -v b="$plain" 'BEGIN{print a/b}')"
printf '| LibTorch 1.13 CPU, fast (1x1-conv linear, grouped-conv attention) | %s | %.2fx |\n' "$fast" "$(awk -v a="$engine" -v b="$fast" 'BEGIN{print a/b}')"
printf '| sio-mapper engine, Vulkan %s | %s | 1 |\n' "${device:-device}" "$engine"
