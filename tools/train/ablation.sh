#!/usr/bin/env bash
# The loss ablation of docs/design/training.md: short matched runs from the same seed on the shipped model's
# data (tools/train/make-lite-model.sh), differing only in the loss, each scored on the held-out Austin renders (austin-val, threshold 0.5).
# Usage: bash tools/train/ablation.sh [WORK_DIR] [STEPS]   (WORK_DIR as for make-lite-model.sh; default 600 steps)
#   VARIANTS="bce-pw3 focal" picks some of the variants below.
set -euo pipefail
cd "$(dirname "$0")/../.."
work=${1:-/tmp/sio-lite}
steps=${2:-600}
train=${BUILD:-build}/tools/train/sio-train
[[ -f $work/data/manifest.json ]] || { echo "ablation: $work/data is missing: run tools/train/make-lite-model.sh first" >&2; exit 2; }
mkdir -p "$work/ablation"
common=(--data "$work/data" --preset lite --epochs 3 --batch 16 --seed 1 --max-steps "$steps" --label-dilate 1 --log-every 100)
declare -A variants=(
    [bce-pw3]="--recon bce --pos-weight 3 --semantic-weight 0"
    [bce-pw3-sem0.1]="--recon bce --pos-weight 3 --semantic-weight 0.1"
    [bce-pw3-sem0.02]="--recon bce --pos-weight 3 --semantic-weight 0.02"
    [focal]="--recon focal --semantic-weight 0"
    [bce-pw3-dice1]="--recon bce --pos-weight 3 --semantic-weight 0 --dice-weight 1"
    [bce-pw3-dice0.3]="--recon bce --pos-weight 3 --semantic-weight 0 --dice-weight 0.3"
)
printf '| variant | steps | val pixel acc | val mIoU | val tolerant mIoU (2 px) | tolerant IoU per class |\n| --- | --- | --- | --- | --- | --- |\n'
for name in ${VARIANTS:-bce-pw3 bce-pw3-sem0.1 bce-pw3-sem0.02 focal bce-pw3-dice1}; do
    out=$work/ablation/$name
    # shellcheck disable=SC2086
    "$train" train "${common[@]}" ${variants[$name]} --out "$out" > "$out.log" 2>&1
    "$train" eval --checkpoint "$out/last.ckpt" --data "$work/austin-val" --split val > "$out.eval.json"
    /usr/bin/python3 - "$name" "$steps" "$out.eval.json" <<'PY'
import json, sys
e = json.load(open(sys.argv[3]))
print("| %s | %s | %.4f | %.4f | %.4f | %s |" % (sys.argv[1], sys.argv[2], e["pixel_accuracy_mean"], e["miou"],
      e["tolerant_miou"], ", ".join("%.3f" % v for v in e["tolerant_iou"])))
PY
done
