#pragma once
// The whole SIO-Net forward on the CPU with engine/reference ops: the ground truth for the Vulkan session.
#include <cstdint>
#include <map>
#include <span>
#include <string>

#include "engine/model/params.h"
#include "engine/model/weights.h"
#include "engine/reference/tensor.h"

namespace engine::model {

// N tiles as plain values. rgb_hwc: N x image_size x image_size x in_channels bytes, row-major HWC (row 0 at
// the top), already masked (non-road pixels as the masker left them); road_coeffs: N x road_coefficients.
struct TileBatch {
    int64_t count = 0;
    std::span<const uint8_t> rgb_hwc;
    std::span<const float> road_coeffs;
};

struct ForwardOptions {
    // false: conv, then batch norm from its running statistics (the definition); true: the folded
    // convolutions of inference_conv() and conv_transpose as sub-pixel conv (what the engine runs).
    bool fold_batch_norm = false;
    FlopCount* flops = nullptr;                                 // adds FLOPs by layer type (see count_flops)
    std::map<std::string, reference::Tensor>* trace = nullptr;  // intermediate activations, see forward.cpp
};

// uint8 -> float: (v / 255 - input_mean[c]) / input_std[c], HWC -> [N, C, H, W]. Throws Error when the
// buffer sizes do not match count and the config.
reference::Tensor normalize_input(const SioNetConfig& config, const TileBatch& tiles);

// Returns [N, out_channels, image_size, image_size] lane probabilities (after output_activation).
// Single-threaded unless reference::set_reference_threads() says otherwise (results are identical).
// The weights must have passed check_weights (load_weights and random_weights guarantee it).
reference::Tensor forward(const Weights& weights, const TileBatch& tiles, const ForwardOptions& options = {});

}  // namespace engine::model
