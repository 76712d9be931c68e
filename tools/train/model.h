#pragma once
// SIO-Net as a LibTorch module, built from the engine's SioNetConfig. Parameters and buffers carry exactly
// the names and shapes of engine::model::parameter_list(config) (tests/tools/train check it), so a
// state_dict is an engine weights file. Each layer is written the way this machine's LibTorch runs fast
// (../shared/notes/libtorch-cpu.md, docs/design/training.md): channels_last convolutions, Linear layers as
// 1x1 convolutions, attention as grouped 1x1 convolutions; parameters stay in the canonical shapes and
// forward() takes reshaped views of them.
#include <torch/torch.h>

#include <cstdint>
#include <string>

#include "engine/model/config.h"
#include "tools/train/error.h"

namespace sio_train {

using engine::model::SioNetConfig;

enum class AttentionKind {
    grouped_conv,  // Q K^T and P V as grouped 1x1 convolutions (K, V as weights), tokens padded: fast here
    matmul,        // softmax(Q K^T / sqrt(dh)) V with torch::matmul: the plain definition, ~30x slower here
};

enum class LinearKind {
    conv1x1,  // token-wise Linear as a 1x1 convolution over a channels_last [1, D, T, N] view (oneDNN)
    matmul,   // torch::linear (reference BLAS in Debian's build)
};

struct ModelOptions {
    AttentionKind attention = AttentionKind::grouped_conv;
    LinearKind linear = LinearKind::conv1x1;
    int64_t token_multiple = 16;  // grouped_conv pads the token count to a multiple of this (oneDNN blocking)
    // A second output head, "derived_head" (a copy of the decoder's last up-step, trainer-only), for samples whose
    // labels are derived by a convention (the aerial tiles) rather than exact (renders): the two label kinds
    // disagree where nothing is painted (docs/design/training.md "Label heads"), and a head per kind lets the
    // shared network learn from both without averaging the conventions. Export picks one head.
    bool derived_head = false;
};

std::string attention_name(AttentionKind k);
AttentionKind parse_attention(const std::string& name);  // "grouped_conv" / "matmul"; throws Error
std::string linear_name(LinearKind k);
LinearKind parse_linear(const std::string& name);  // "conv1x1" / "matmul"; throws Error

// A leaf holding a layer's tensors under PyTorch's names: weight/bias, and running_mean/running_var buffers
// for batch norms.
struct TensorsImpl : torch::nn::Module {
    torch::Tensor weight, bias, running_mean, running_var;
};
TORCH_MODULE(Tensors);

// conv (padding kernel / 2) + norm + activation: cnn_enc.<i> and reducer.convs.<i>.
struct ConvBlockImpl : torch::nn::Module {
    Tensors conv{nullptr}, norm{nullptr};
};
TORCH_MODULE(ConvBlock);

struct BlockImpl : torch::nn::Module {
    Tensors norm1{nullptr}, norm2{nullptr}, in_proj{nullptr}, out_proj{nullptr}, fc1{nullptr}, fc2{nullptr};
};
TORCH_MODULE(Block);

struct TransformerImpl : torch::nn::Module {
    Tensors patch_embed{nullptr}, road_embed{nullptr}, norm{nullptr};
    torch::Tensor pos_embed;
    torch::nn::ModuleList blocks;
};
TORCH_MODULE(Transformer);

struct ReducerImpl : torch::nn::Module {
    torch::nn::ModuleList convs;
    Tensors fc{nullptr};
};
TORCH_MODULE(Reducer);

// decoder.<j>: up (conv to 4C + PixelShuffle, or ConvTranspose2d), norm (absent on the last block).
struct UpBlockImpl : torch::nn::Module {
    Tensors up{nullptr}, norm{nullptr};
};
TORCH_MODULE(UpBlock);

class SioNetImpl : public torch::nn::Module {
public:
    // Validates the config (engine::model::validate). Initialisation draws from torch's global generator
    // (seed it with torch::manual_seed for reproducible weights); docs/design/training.md lists the scheme.
    explicit SioNetImpl(const SioNetConfig& config, ModelOptions options = {});

    // uint8 RGB tiles [N, H, W, C] (HWC, as decoded) -> normalized float [N, C, H, W] in channels_last.
    torch::Tensor normalize(const torch::Tensor& rgb_nhwc) const;

    // images: normalize()'s output; coeffs [N, road_coefficients] float. Returns the output LOGITS
    // [N, out_channels, H, W] (channels_last): the engine's probabilities are sigmoid(logits); losses use
    // the logits for numerical stability. BatchNorm uses batch statistics in train() mode and updates the
    // running statistics (momentum 0.1), the running statistics in eval() mode.
    // derived: optional float [N], 1 = take that sample's logits from derived_head (needs options().derived_head);
    // undefined: every sample from the decoder's own last layer.
    torch::Tensor forward(const torch::Tensor& images, const torch::Tensor& coeffs, const torch::Tensor& derived = {});

    // Export of the derived head: copies derived_head into the decoder's last up-step (in place; no-op without one).
    void adopt_derived_head();

    const SioNetConfig& config() const { return config_; }
    const ModelOptions& options() const { return options_; }

private:
    torch::Tensor act(const torch::Tensor& x, engine::model::Activation a) const;
    torch::Tensor norm(const torch::Tensor& x, const Tensors& t, engine::model::NormKind kind) const;
    torch::Tensor linear(const torch::Tensor& tokens, const Tensors& t) const;  // [T, N, in] -> [T, N, out]
    torch::Tensor attention(const torch::Tensor& qkv, int64_t real_tokens) const;
    torch::Tensor transformer_forward(const torch::Tensor& images, const torch::Tensor& coeffs);
    torch::Tensor reducer_forward(const torch::Tensor& tokens);
    torch::Tensor conv_block(const torch::Tensor& x, const ConvBlock& b, int64_t stride, int64_t kernel,
                             engine::model::NormKind nk, engine::model::Activation a) const;
    torch::Tensor up_block(const torch::Tensor& x, const UpBlock& b, bool last) const;
    torch::Tensor up_conv(const torch::Tensor& x, const Tensors& up) const;  // the up-step without norm / activation

    SioNetConfig config_;
    ModelOptions options_;
    Transformer transformer_{nullptr};
    Reducer reducer_{nullptr};
    torch::nn::ModuleList cnn_enc_, decoder_;
    Tensors derived_head_{nullptr};
};
TORCH_MODULE(SioNet);

// Every parameter and buffer under its dotted name (named_parameters + named_buffers).
std::map<std::string, torch::Tensor> named_tensors(const torch::nn::Module& module);

}  // namespace sio_train
