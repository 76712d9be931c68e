#!/usr/bin/env bash
# Reproduces the shipped model models/sio-lite.safetensors on this 2-core machine (docs/MODEL.md):
#   1. the datasets: rendered tiles of real HD maps and procedural towns plus real aerial-lanes tiles (train),
#      renders of the Argoverse 2 Austin map (held out: validation; scored twice, on every lane line and on the
#      vehicle lanes' only), and 4 held-out real aerial tiles;
#      the labels of the training set keep lanes outside the road mask (as the shipped model was trained);
#      the two validation sets drop them (what the masked input cannot show is not scored);
#   2. training (sio-train train; resumes from $RUN/last.ckpt when run again after an interruption);
#   3. export of the best epoch to WORK/base.safetensors (the model shipped until session 10), then stage 2: a
#      fine-tune of one epoch from it on 12 000 fresh tiles of the corrected renderer (no cars on bike lanes since
#      session 12) with fewer, more varied towns, some of whose streets have two-way cycle tracks (docs/MODEL.md
#      "Experiment (session 10)", "Experiment (session 12)"), exported to OUT, and the validation figures as JSON
#      at the threshold the selection rule picks (printed with the headline figures).
# Usage: bash tools/train/make-lite-model.sh [WORK_DIR]   (default /tmp/sio-lite; needs ~4 GB)
# Environment: BUILD (default build), DATA_DIR (../shared/data), MINUTES (training budget, default 95),
#   EPOCHS (default 3), AERIAL_EDGES (the aerial labels' outer lane edges: solid, the default; none, left out of
#   the labels; or ignore, left out of the labels and written as <id>.ignore.png masks that the loss and the
#   metrics skip; the session-3 experiment in docs/MODEL.md used AERIAL_EDGES=none EPOCHS=5 MINUTES=110, the
#   session-4 one AERIAL_EDGES=ignore), AERIAL_UNSCORED (comma-separated classes the aerial tiles' derived labels
#   cannot tell, not scored on those tiles: broken, solid, yellow; default none), DICE (weight of the soft Dice
#   term of the loss, docs/design/training.md; default 0), TOWN_YELLOW (BROKEN,SOLID: shares of the towns' 1+1
#   streets with a single broken / solid yellow centre line, default 0,0; the session-7 experiment used 0.35,0.15),
#   TOWN_EDGES (share of the towns' streets with painted white solid edge lines, the rest bare kerbs; default 1),
#   DERIVED_HEAD (1: train a second output head for the aerial tiles' derived labels, `sio-train train
#   --derived-head`; default 0), HEAD (the head OUT gets from such a model: exact, the default, or derived; the
#   other one is written beside it as OUT's name with -exact / -derived; the session-8 experiment in docs/MODEL.md
#   used DERIVED_HEAD=1 TOWN_EDGES=0.5), HELDOUT_MAP (the real HD map held out whole for model selection and the
#   headline figures: argoverse-ATX, the default, or another of the --maps names, e.g. argoverse-PIT, the session-9
#   experiment; its renders go to WORK/austin-val for ATX, else WORK/<name>-val), OUT (default
#   models/sio-lite.safetensors), SURFACE_GAP_CLOSE (the training renders: road-surface gaps narrower than this
#   many metres are asphalt, `sio-world dataset --surface-gap-close-m`; default 0, the renders the base model
#   was trained on; 1 is the renderer's default since session 9, docs/MODEL.md "Diagnosis (session 9)"; the
#   held-out renders always use the renderer's default), FINETUNE (1, the default: stage 2 above,
#   `sio-train train --init-weights`, WORK/finetune; 0: the base model is OUT, which reproduces the model shipped
#   until session 10), FT_TILES, FT_SEED (the fine-tune set: 12000 tiles, seed 11), FT_TOWNS, FT_TOWN_EDGES,
#   FT_TOWN_UNMARKED, FT_TOWN_LANE_WIDTHS, FT_TOWN_YELLOW (its procedural towns: how many, the share of streets with
#   painted edge lines, the share of 1+1 streets without paint, the lane-width range MIN,MAX, the broken / solid
#   single yellow shares; defaults 4, 0.5, 0.25, 2.7,4.0, 0,0: the shipped model's; the session-9 fine-tune in
#   docs/MODEL.md used 12, 1, 0, 3,3.6), FT_BROKEN_YELLOW (the share of the fine-tune set's rendered white broken
#   lines painted and labelled yellow broken instead, `sio-world dataset --broken-to-yellow-share`; default 0),
#   FT_TOWN_CYCLE_TRACKS (the share of its towns' painted two-way streets with a two-way cycle track,
#   `--town-cycle-track-share`; default 0.4), FT_VEHICLES_ON_BIKE_LANES (1: its renders draw traffic on bike lanes
#   too, as before session 12; default 0; FT_TOWN_CYCLE_TRACKS=0 FT_VEHICLES_ON_BIKE_LANES=1 is the session-10
#   model's stage 2), FT_MINUTES (the fine-tune's budget, default 90). The base set is always rendered with traffic
#   on bike lanes (`--vehicles-on-bike-lanes`: the renders the base model was trained on); the held-out sets as
#   the renderer does by default.
set -euo pipefail
cd "$(dirname "$0")/../.."
work=${1:-/tmp/sio-lite}
build=${BUILD:-build}
data_dir=${DATA_DIR:-$(cd .. && pwd)/shared/data}
minutes=${MINUTES:-95}
epochs=${EPOCHS:-3}
aerial_edges=${AERIAL_EDGES:-solid}
aerial_unscored=${AERIAL_UNSCORED:-}
dice=${DICE:-0}
town_yellow=${TOWN_YELLOW:-0,0}
town_edges=${TOWN_EDGES:-1}
derived_head=${DERIVED_HEAD:-0}
head=${HEAD:-exact}
head_args=()
[[ $derived_head == 1 ]] && head_args=(--derived-head)
case $head in
    exact | derived) ;;
    *) echo "make-lite-model: HEAD must be exact or derived (got '$head')" >&2; exit 2 ;;
esac
unscored_args=()
[[ -n $aerial_unscored ]] && unscored_args=(--aerial-unscored-classes "$aerial_unscored")
out=${OUT:-models/sio-lite.safetensors}
heldout_map=${HELDOUT_MAP:-argoverse-ATX}
gap_close=${SURFACE_GAP_CLOSE:-0}
finetune=${FINETUNE:-1}
ft_tiles=${FT_TILES:-12000}
ft_minutes=${FT_MINUTES:-90}
ft_seed=${FT_SEED:-11}
ft_towns=${FT_TOWNS:-4}
ft_town_yellow=${FT_TOWN_YELLOW:-0,0}
ft_town_edges=${FT_TOWN_EDGES:-0.5}
ft_town_unmarked=${FT_TOWN_UNMARKED:-0.25}
ft_town_lane_widths=${FT_TOWN_LANE_WIDTHS:-2.7,4.0}
ft_broken_yellow=${FT_BROKEN_YELLOW:-0}
ft_cycle_tracks=${FT_TOWN_CYCLE_TRACKS:-0.4}
ft_bike_traffic=${FT_VEHICLES_ON_BIKE_LANES:-0}
[[ $finetune == 1 && $derived_head == 1 ]] && { echo "make-lite-model: FINETUNE=1 needs DERIVED_HEAD=0 (set FINETUNE=0)" >&2; exit 2; }
maps=karlsruhe,argoverse-PIT,argoverse-MIA,argoverse-ATX,apollo,opendrive
[[ ,$maps, == *,$heldout_map,* ]] || { echo "make-lite-model: HELDOUT_MAP must be one of $maps (got '$heldout_map')" >&2; exit 2; }
# The Austin folder keeps its historical name, so that the default run writes what docs/MODEL.md names.
heldout=$([[ $heldout_map == argoverse-ATX ]] && echo austin || echo "$heldout_map")
case $aerial_edges in
    solid | none | ignore) ;;
    *) echo "make-lite-model: AERIAL_EDGES must be solid, none or ignore (got '$aerial_edges')" >&2; exit 2 ;;
esac
world=$build/tools/sio-world/sio-world
train=$build/tools/train/sio-train
for exe in "$world" "$train"; do
    [[ -x $exe ]] || { echo "make-lite-model: $exe is missing: build first (cmake --build $build)" >&2; exit 2; }
done
[[ -d $data_dir/hdmaps && -d $data_dir/aerial-lanes ]] || { echo "make-lite-model: $data_dir lacks hdmaps/ or aerial-lanes/" >&2; exit 3; }
mkdir -p "$work"

# Whole maps and whole aerial tiles are held out: Austin (renders) and one aerial tile per city.
aerial_train=sat_2,sat_3,sat_4,sat_8,sat_9,sat_10,sat_14,sat_15,sat_16,sat_20,sat_21,sat_23,sat_24,sat_26,sat_27,sat_29,sat_30,sat_32,sat_33,sat_34
aerial_val=sat_1,sat_7,sat_13,sat_19
# A training set (every source, the held-out map as its selection split) unless DIR already has one:
# training_set DIR TILES SEED GAP_CLOSE_M TOWNS TOWN_EDGES TOWN_UNMARKED TOWN_LANE_WIDTHS TOWN_YELLOW BROKEN_YELLOW
# CYCLE_TRACKS BIKE_TRAFFIC. The base set and the fine-tune's differ only in these.
training_set() {
    [[ -f $1/manifest.json ]] && return
    rm -rf "$1"
    local traffic=()
    [[ ${12} == 1 ]] && traffic=(--vehicles-on-bike-lanes)
    "$world" dataset --out "$1.tmp" --data-dir "$data_dir" --tiles "$2" --val-share 0.033 --seed "$3" \
        --maps "$maps" --towns "$5" --town-yellow-shares "$9" --town-edge-line-share "$6" --val "$heldout_map" \
        --town-unmarked-share "$7" --town-lane-widths "$8" --surface-gap-close-m "$4" --broken-to-yellow-share "${10}" \
        --aerial "$aerial_train" --aerial-share 0.25 --shift-max-px 1 --keep-labels-outside-mask \
        --aerial-outer-edges "$aerial_edges" --town-cycle-track-share "${11}" "${traffic[@]}" "${unscored_args[@]}"
    mv "$1.tmp" "$1"
}
training_set "$work/data" 31000 1 "$gap_close" 12 "$town_edges" 0 3,3.6 "$town_yellow" 0 0 1
if [[ ! -f $work/aerial-val/manifest.json ]]; then
    rm -rf "$work/aerial-val"
    "$world" dataset --out "$work/aerial-val.tmp" --data-dir "$data_dir" --tiles 800 --seed 2 \
        --aerial "$aerial_val" --val "$aerial_val" --aerial-outer-edges "$aerial_edges" "${unscored_args[@]}"
    mv "$work/aerial-val.tmp" "$work/aerial-val"
fi

# The headline validation: the held-out map's renders again, labels only where the masked input shows the road,
# rendered as the renderer does by default (gaps between lanes closed: no kerb line inside the road).
if [[ ! -f $work/$heldout-val/manifest.json ]]; then
    rm -rf "$work/$heldout-val"
    "$world" dataset --out "$work/$heldout-val.tmp" --data-dir "$data_dir" --tiles 1000 --seed 3 --shift-max-px 1 \
        --maps "$heldout_map" --val "$heldout_map"
    mv "$work/$heldout-val.tmp" "$work/$heldout-val"
fi
# The same tiles scored on the vehicle lanes only (since session 11): the boundaries only bike lanes have keep
# their paint but are neither labelled nor scored (docs/MODEL.md "Diagnosis (session 11)": most of the Austin
# map's label pixels are a two-way cycle track's).
if [[ ! -f $work/$heldout-vehicle-val/manifest.json ]]; then
    rm -rf "$work/$heldout-vehicle-val"
    "$world" dataset --out "$work/$heldout-vehicle-val.tmp" --data-dir "$data_dir" --tiles 1000 --seed 3 --shift-max-px 1 \
        --maps "$heldout_map" --val "$heldout_map" --unscored-lane-kinds BIKE
    mv "$work/$heldout-vehicle-val.tmp" "$work/$heldout-vehicle-val"
fi

# The recipe's network, batch and loss, for the base training and the fine-tune alike.
recipe=(--preset lite --batch 16 --recon bce --pos-weight 3 --label-dilate 1 --semantic-weight 0 --dice-weight "$dice" --seed 1)
"$train" train --data "$work/data" --out "$work/run" "${recipe[@]}" --epochs "$epochs" --max-minutes "$minutes" \
    "${head_args[@]}"
if [[ $derived_head == 1 ]]; then
    other=$([[ $head == exact ]] && echo derived || echo exact)
    "$train" export --checkpoint "$work/run/best.ckpt" --out "${out%.safetensors}-$other.safetensors.tmp" --head "$other"
    mv "${out%.safetensors}-$other.safetensors.tmp" "${out%.safetensors}-$other.safetensors"
fi
if [[ $finetune == 1 ]]; then
    # Stage 2 (since session 10): one epoch from the base model on fresh tiles of the corrected renderer (gaps
    # between lane polygons closed) and towns that are a third of the tiles, not half, with bare kerbs, unpainted
    # streets and a wider range of lane widths; at a fifth of the base's peak rate; an interrupted run resumes.
    base=$work/base.safetensors
    "$train" export --checkpoint "$work/run/best.ckpt" --out "$base.tmp" --head exact
    mv "$base.tmp" "$base"
    training_set "$work/finetune-data" "$ft_tiles" "$ft_seed" 1 "$ft_towns" "$ft_town_edges" "$ft_town_unmarked" \
        "$ft_town_lane_widths" "$ft_town_yellow" "$ft_broken_yellow" "$ft_cycle_tracks" "$ft_bike_traffic"
    "$train" train --data "$work/finetune-data" --out "$work/finetune" "${recipe[@]}" --epochs 1 --lr 4e-4 --warmup 50 \
        --init-weights "$base" --max-minutes "$ft_minutes"
    "$train" export --checkpoint "$work/finetune/last.ckpt" --out "$out.tmp" --head exact
else
    "$train" export --checkpoint "$work/run/best.ckpt" --out "$out.tmp" --head "$head"
fi
mv "$out.tmp" "$out"
# The selection rule (docs/MODEL.md "Validation figures"): the lowest of 0.5 / 0.6 / 0.7 whose pixel accuracy on
# the selection split reaches 99.3 % (0.7 when none does); the held-out sets are scored at it.
json_number() { grep -o "\"$1\":[0-9.eE+-]*" "$2" | head -1 | cut -d: -f2; }
# The selection split is the one of the set OUT was trained on last (the fine-tune's, rendered as the held-out sets).
selection=$work/data
[[ $finetune == 1 ]] && selection=$work/finetune-data
threshold=""
for t in 0.5 0.6 0.7; do
    "$train" eval --weights "$out" --data "$selection" --split val --threshold "$t" > "$work/eval-selection-$t.json"
    acc=$(json_number pixel_accuracy_mean "$work/eval-selection-$t.json")
    if [[ -z $threshold ]] && awk -v a="$acc" 'BEGIN { exit !(a >= 0.993) }'; then threshold=$t; fi
done
threshold=${threshold:-0.7}
cp "$work/eval-selection-$threshold.json" "$work/eval-selection.json"
for set in "$heldout" "$heldout-vehicle" aerial; do
    "$train" eval --weights "$out" --data "$work/$set-val" --split val --threshold "$threshold" > "$work/eval-$set.json"
    echo "make-lite-model: $set-val at T = $threshold: pixel accuracy $(json_number pixel_accuracy_mean "$work/eval-$set.json"), tolerant mIoU $(json_number tolerant_miou "$work/eval-$set.json")"
done
echo "make-lite-model: $out; validation at the selection rule's T = $threshold: $work/eval-$heldout.json ($heldout_map renders), $work/eval-$heldout-vehicle.json (the same, vehicle lanes only), $work/eval-aerial.json (real aerial), $work/eval-selection.json (the epoch-selection split)"
