#pragma once
// `sio-train show`: a picture of a model's predictions next to the labels, for the model card and for looking
// at what a network does on real tiles. One row per sample: masked input | label over the input | prediction
// (probability > threshold) over the input. Colours: white broken cyan, white solid white, yellow yellow.
#include <cstdint>
#include <string>
#include <vector>

#include "tools/train/model.h"

namespace sio_train {

struct ShowOptions {
    std::string data_dir, split = "val", out_png;
    std::vector<int64_t> samples;  // indices into the split (sorted ids); empty: the first `count`
    int64_t count = 4;
    double threshold = 0.5;
    int64_t columns = 1;  // rows of three panels are laid out in this many columns
};

// Writes the picture (PNG, via a .tmp rename) and returns the number of samples drawn. Throws Error naming the
// file on unreadable samples or an unwritable output.
int64_t show_predictions(SioNetImpl& model, const ShowOptions& options);

}  // namespace sio_train
