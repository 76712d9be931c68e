#pragma once
// Conversions between the LibTorch module and the engine's Weights (safetensors via engine::model), and the
// LibTorch forward of engine weights (the LibTorch side of the engine parity test).
#include <torch/torch.h>

#include <string>

#include "engine/model/forward.h"
#include "engine/model/weights.h"
#include "engine/reference/tensor.h"
#include "tools/train/model.h"

namespace sio_train {

// fp32 copies of every tensor of parameter_list(model.config()), checked by engine::model::check_weights.
engine::model::Weights to_engine_weights(SioNetImpl& model);

// Copies every tensor of `weights` into the model (configs must be equal). Throws Error naming the tensor
// on a missing name or a shape mismatch.
void load_engine_weights(SioNetImpl& model, const engine::model::Weights& weights);

// A model built from the weights' config with the weights loaded, in eval() mode.
SioNet model_from_weights(const engine::model::Weights& weights, ModelOptions options = {});

torch::Tensor to_torch(const engine::reference::Tensor& t);
engine::reference::Tensor to_reference(const torch::Tensor& t);

// LibTorch's forward of engine weights on engine tiles: [N, out_channels, H, W] probabilities (sigmoid),
// computed in eval() mode (batch norm from running statistics), in batches of at most `batch` tiles.
engine::reference::Tensor libtorch_forward(SioNetImpl& model, const engine::model::TileBatch& tiles, int64_t batch = 8);

}  // namespace sio_train
