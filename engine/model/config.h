#pragma once
// SIO-Net's architecture as data. Every number the network is built from lives here; the weights file
// carries this config (as JSON) in its metadata, so a file always says which network it belongs to.
// docs/design/sionet.md explains each field: what the paper says and what was chosen.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "engine/model/error.h"
#include "engine/reference/activation.h"

namespace engine::model {

using reference::Activation;

enum class NormKind {
    none,
    batch,     // BatchNorm2d with running statistics, folded into the preceding convolution at inference
    group,     // GroupNorm(norm_groups, C)
    instance,  // InstanceNorm2d(C, affine=True) == GroupNorm(C, C)
};

enum class UpKind {
    conv_pixel_shuffle,  // conv up_kernel x up_kernel (pad up_kernel/2) to 4 C, then PixelShuffle(2)
    conv_transpose,      // ConvTranspose2d(kernel 2, stride 2)
};

enum class PosEncoding {
    learned,  // one learned vector per patch token (pos_embed [patch tokens, width])
    none,
};

// One 3x3 convolution of the reducer (padding kernel / 2).
struct ReducerConv {
    int64_t channels = 0;
    int64_t stride = 2;
    bool operator==(const ReducerConv&) const = default;
};

struct SioNetConfig {
    std::string name = "lite";

    // Input: uint8 RGB tiles (masked outside the road), value v of channel c becomes (v / 255 - mean[c]) / std[c].
    int64_t image_size = 256;
    int64_t in_channels = 3;
    std::vector<double> input_mean{0.485, 0.456, 0.406};
    std::vector<double> input_std{0.229, 0.224, 0.225};

    // Road shape: coefficient k becomes token (c_k * road_coeff_scale[k]) * road_embed.weight[k]
    // + road_embed.bias[k]; the bias doubles as the token's type/position embedding.
    int64_t road_coefficients = 3;
    std::vector<double> road_coeff_scale{1.0, 1.0, 1.0};

    // Transformer encoder E_t (pre-norm blocks: x += attn(LN1 x); x += fc2(act(fc1(LN2 x)))).
    int64_t patch_size = 16;
    int64_t width = 128;
    int64_t depth = 4;
    int64_t heads = 4;
    int64_t mlp_hidden = 512;
    Activation mlp_activation = Activation::gelu;
    PosEncoding pos_encoding = PosEncoding::learned;
    double ln_eps = 1e-5;
    bool final_norm = true;  // a last LayerNorm after the blocks (ViT)

    // Reducer: patch tokens as a grid -> convs -> flatten -> linear to (fusion_channels, s, s), where
    // s = image_size / 2^(encoder blocks) is the size of the conv encoder's output.
    std::vector<ReducerConv> reducer_convs{{128, 2}, {128, 2}, {64, 1}, {32, 1}};
    int64_t reducer_kernel = 3;
    NormKind reducer_norm = NormKind::batch;
    Activation reducer_activation = Activation::relu;
    int64_t fusion_channels = 128;
    Activation reducer_fc_activation = Activation::none;

    // Convolutional encoder E_c: block i = conv(kernel, stride 2, pad kernel/2) + norm + activation.
    std::vector<int64_t> encoder_channels{16, 16, 32, 64, 128, 128};
    int64_t conv_kernel = 3;
    NormKind norm = NormKind::batch;
    int64_t norm_groups = 8;  // group norm only
    double norm_eps = 1e-5;
    Activation activation = Activation::relu;
    double leaky_slope = 0.01;  // leaky_relu only (all activations of the model)

    // Decoder: block j takes concat(previous, encoder block at the same size) and doubles the size. One block
    // per encoder block (the paper's five end at half the tile size); the last has decoder_channels.back()
    // output channels, no norm and output_activation.
    std::vector<int64_t> decoder_channels{128, 64, 32, 16, 16, 3};
    UpKind up_kind = UpKind::conv_pixel_shuffle;
    int64_t up_kernel = 3;  // conv_pixel_shuffle only
    Activation output_activation = Activation::sigmoid;

    bool operator==(const SioNetConfig&) const = default;

    // Derived sizes.
    int64_t grid_size() const { return image_size / patch_size; }
    int64_t patch_tokens() const { return grid_size() * grid_size(); }
    int64_t tokens() const { return patch_tokens() + road_coefficients; }
    int64_t head_dim() const { return width / heads; }
    int64_t bottleneck_size() const;  // spatial size of f_c and of the reducer output
    int64_t out_channels() const { return decoder_channels.empty() ? 0 : decoder_channels.back(); }
};

// The small network that trains and runs on 2 CPU cores (../shared/notes/libtorch-cpu.md).
SioNetConfig lite_config();
// The numbers of the paper (4x4 patches, 784 wide, 5 blocks, 4099 tokens).
SioNetConfig paper_config();
// "lite" or "paper"; throws Error for other names.
SioNetConfig preset(std::string_view name);

// Throws Error naming the first inconsistent field (sizes that do not divide, a reducer that misses the
// bottleneck size, mismatched list lengths, ...).
void validate(const SioNetConfig& config);

// JSON text with every field; config_from_json requires every field, rejects unknown ones, and validates.
// `where` prefixes error messages (e.g. the weights file name).
std::string to_json(const SioNetConfig& config);
SioNetConfig config_from_json(std::string_view text, std::string_view where = "config");

std::string norm_name(NormKind k);
std::string up_kind_name(UpKind k);
std::string pos_encoding_name(PosEncoding k);

}  // namespace engine::model
