#pragma once
// The canonical parameter list of a config: PyTorch-style dotted names, shapes and roles. It is the contract
// with any trainer: a state_dict with these names and shapes (BatchNorm's num_batches_tracked may be present
// and is ignored) is a valid SIO-Net weights file for the config.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "engine/model/config.h"
#include "engine/reference/tensor.h"

namespace engine::model {

enum class ParamRole {
    conv_weight,      // [OC, IC, K, K]
    conv_bias,        // [OC]
    up_weight,        // conv_pixel_shuffle: [4 OC, IC, K, K]; conv_transpose: [IC, OC, 2, 2]
    up_bias,          // [4 OC] or [OC]
    linear_weight,    // [out, in] (torch.nn.Linear)
    linear_bias,      // [out]
    norm_weight,      // gamma [C] of a layer/batch/group norm
    norm_bias,        // beta [C]
    bn_running_mean,  // buffers of BatchNorm2d, not trainable
    bn_running_var,
    pos_embed,          // [patch tokens, width]
    road_embed_weight,  // [road_coefficients, width]
    road_embed_bias,    // [road_coefficients, width]
};

struct ParamSpec {
    std::string name;
    reference::Shape shape;
    ParamRole role;
    int64_t fan_in = 1;     // inputs seen by one output (initialisation)
    bool trainable = true;  // false for BatchNorm running statistics (torch buffers)
};

// In forward order. Names: transformer.{patch_embed,pos_embed,road_embed,blocks.i.{norm1,attn.in_proj,
// attn.out_proj,norm2,mlp.fc1,mlp.fc2},norm}, reducer.{convs.i.{conv,norm},fc}, cnn_enc.i.{conv,norm},
// decoder.j.{up,norm}; each with .weight/.bias (and .running_mean/.running_var for batch norms).
std::vector<ParamSpec> parameter_list(const SioNetConfig& config);

// Trainable values (what sum(p.numel() for p in model.parameters()) gives in PyTorch).
int64_t parameter_count(const SioNetConfig& config);

// Prefixes shared by parameter_list and the forward.
std::string block_prefix(int64_t i);    // "transformer.blocks.<i>"
std::string reducer_prefix(int64_t i);  // "reducer.convs.<i>"
std::string encoder_prefix(int64_t i);  // "cnn_enc.<i>"
std::string decoder_prefix(int64_t j);  // "decoder.<j>"

// Input channels of decoder block j: concat(fusion, last encoder) for j = 0, else concat(previous decoder
// block, encoder block at the same size).
int64_t decoder_in_channels(const SioNetConfig& config, int64_t j);

// FLOPs (2 x multiply-adds of convolutions, linear layers and attention matmuls; bias, norms and
// activations are not counted) per tile, by layer type: patch_embed, attn_proj, attention, mlp,
// reducer_conv, reducer_fc, encoder_conv, decoder_up.
using FlopCount = std::map<std::string, double>;
FlopCount count_flops(const SioNetConfig& config);
double total(const FlopCount& flops);

}  // namespace engine::model
