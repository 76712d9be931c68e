#pragma once
// Training checkpoints: model parameters and buffers, optimizer state, position (epoch, batch, step), the
// best validation score and torch's RNG state, with the config as JSON. Written to <path>.tmp, then renamed,
// so an interruption during the write leaves the previous checkpoint intact.
#include <torch/torch.h>

#include <cstdint>
#include <string>

#include "tools/train/model.h"

namespace sio_train {

struct TrainState {
    int64_t epoch = 0;         // the epoch in progress (0-based)
    int64_t batch = 0;         // the next batch of that epoch
    int64_t step = 0;          // optimizer steps so far
    double best_score = -1.0;  // best validation tolerant mIoU so far
    std::string options_json;  // the training options the run started with (informational)
};

void save_checkpoint(const std::string& path, SioNetImpl& model, torch::optim::Optimizer& optimizer,
                     const TrainState& state);

// The config stored in a checkpoint (to build the model before load_checkpoint). Throws Error naming the file.
SioNetConfig checkpoint_config(const std::string& path);

// Restores model, optimizer and torch's RNG; the checkpoint's config must equal model.config().
TrainState load_checkpoint(const std::string& path, SioNetImpl& model, torch::optim::Optimizer& optimizer);

// The model a checkpoint holds, built and loaded from one read of the file: its config and whether it has a
// derived_head (ModelOptions::derived_head; absent in older checkpoints: no) come from the checkpoint, the other
// options from `options`. In eval() mode.
SioNet model_from_checkpoint(const std::string& path, ModelOptions options = {});

// Model tensors only (export): builds nothing, checks the config.
void load_checkpoint_model(const std::string& path, SioNetImpl& model);

}  // namespace sio_train
