#pragma once
// SIO-Net weights: a config plus one fp32 tensor per entry of parameter_list(config).
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "engine/model/config.h"
#include "engine/model/params.h"
#include "engine/reference/conv2d.h"
#include "engine/reference/tensor.h"

namespace engine::model {

// The metadata key under which a weights file stores to_json(config).
inline constexpr const char* kConfigMetadataKey = "sio_config";

struct Weights {
    SioNetConfig config;
    std::map<std::string, reference::Tensor> tensors;

    // Throws Error naming the tensor when it is absent.
    const reference::Tensor& at(const std::string& name) const;
};

// Checks every tensor against parameter_list(config): present, the right shape, finite; no others.
// `where` (a file name) starts the one-line error message, which names the tensor.
void check_weights(const Weights& weights, const std::string& where = "weights");

// Reads a safetensors file whose __metadata__["sio_config"] holds the config. F32 tensors are taken as
// they are, F16 / BF16 / F64 converted; BatchNorm "*.num_batches_tracked" tensors (PyTorch state_dict
// buffers) are ignored; anything else that is not in the config's list, or a missing tensor, a wrong shape,
// a non-float dtype, NaN or Inf, is an Error naming the file and the tensor.
Weights load_weights(const std::string& path);

// Writes F32 tensors in parameter_list order with the config in the metadata (after check_weights).
void save_weights(const std::string& path, const Weights& weights);

// The element-wise mean of models of one config ("model soup": fine-tunes of one base model, averaged, often
// beat each of them; docs/MODEL.md). Batch-norm statistics are averaged like the rest. Throws Error when the
// list is empty or two configs differ (naming the first that does).
Weights average_weights(const std::vector<Weights>& models);

// Seeded random weights for tests and benchmarks, the same on every platform (own normal sampler on
// std::mt19937_64). Conv/linear weights N(0, 2 / fan_in) (Kaiming, ReLU gain) so activations stay O(1);
// biases and batch-norm statistics small and non-trivial so that folding and bias paths are exercised.
Weights random_weights(const SioNetConfig& config, uint64_t seed);

// The convolution an inference engine runs for a conv layer ("cnn_enc.<i>", "reducer.convs.<i>",
// "decoder.<j>"): weights [OC', IC, K, K] and bias [OC'] with a batch norm folded in. For decoder blocks the
// result is always the sub-pixel form (conv with padding K/2 to 4 OC, then pixel_shuffle(2)); a
// conv_transpose up-step is converted exactly (K = 1). Group/instance norms are not folded (they stay
// separate ops). Throws Error for unknown layer names.
reference::ConvWeights inference_conv(const Weights& weights, const std::string& layer);

}  // namespace engine::model
