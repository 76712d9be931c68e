// SIO-Net in LibTorch: construction (names and shapes of parameter_list, PyTorch default initialisation) and
// the forward pass in the layouts that are fast in Debian's LibTorch 1.13 (docs/design/training.md).
#include "tools/train/model.h"

#include <cmath>
#include <limits>

#include "engine/model/params.h"

namespace sio_train {
namespace {

using engine::model::Activation;
using engine::model::NormKind;

torch::Tensor uniform(torch::IntArrayRef shape, double bound) { return torch::empty(shape).uniform_(-bound, bound); }

// PyTorch's Conv2d / Linear default (kaiming_uniform a = sqrt 5): weight and bias U(+-1 / sqrt(fan_in)).
Tensors make_affine(torch::IntArrayRef weight_shape, int64_t bias_size, int64_t fan_in) {
    Tensors t;
    const double bound = 1.0 / std::sqrt(static_cast<double>(fan_in));
    t->weight = t->register_parameter("weight", uniform(weight_shape, bound));
    t->bias = t->register_parameter("bias", uniform({bias_size}, bound));
    return t;
}

Tensors make_conv(int64_t oc, int64_t ic, int64_t k) { return make_affine({oc, ic, k, k}, oc, ic * k * k); }

// nn.MultiheadAttention's in_proj: xavier_uniform weight, zero bias; its out_proj: Linear weight, zero bias.
Tensors make_attention_proj(int64_t out, int64_t in, bool xavier) {
    Tensors t = make_affine({out, in}, out, in);
    torch::NoGradGuard no_grad;
    if (xavier) torch::nn::init::xavier_uniform_(t->weight);
    t->bias.zero_();
    return t;
}

Tensors make_norm(NormKind kind, int64_t channels) {
    if (kind == NormKind::none) return nullptr;
    Tensors t;
    t->weight = t->register_parameter("weight", torch::ones({channels}));
    t->bias = t->register_parameter("bias", torch::zeros({channels}));
    if (kind == NormKind::batch) {
        t->running_mean = t->register_buffer("running_mean", torch::zeros({channels}));
        t->running_var = t->register_buffer("running_var", torch::ones({channels}));
    }
    return t;
}

Tensors make_layer_norm(int64_t channels) { return make_norm(NormKind::group, channels); }

const std::vector<int64_t> kOnes{1, 1}, kZeros{0, 0};

torch::Tensor channels_last(const torch::Tensor& x) { return x.contiguous(torch::MemoryFormat::ChannelsLast); }

// torch::pixel_shuffle(x, 2) for a channels_last x as one strided copy: in memory [N][H][W][C][2][2] ->
// [N][H][2][W][2][C]. Its backward is the reverse copy; LibTorch's own pixel_unshuffle backward on
// channels_last measured ~7x slower than the forward.
torch::Tensor pixel_shuffle_channels_last(const torch::Tensor& x) {
    const int64_t n = x.size(0), c = x.size(1) / 4, h = x.size(2), w = x.size(3);
    return x.permute({0, 2, 3, 1})
        .reshape({n, h, w, c, 2, 2})
        .permute({0, 1, 4, 2, 5, 3})
        .reshape({n, 2 * h, 2 * w, c})
        .permute({0, 3, 1, 2});
}

}  // namespace

std::string attention_name(AttentionKind k) { return k == AttentionKind::grouped_conv ? "grouped_conv" : "matmul"; }
AttentionKind parse_attention(const std::string& name) {
    if (name == "grouped_conv") return AttentionKind::grouped_conv;
    if (name == "matmul") return AttentionKind::matmul;
    throw Error("unknown attention kind \"" + name + "\" (expected grouped_conv or matmul)");
}
std::string linear_name(LinearKind k) { return k == LinearKind::conv1x1 ? "conv1x1" : "matmul"; }
LinearKind parse_linear(const std::string& name) {
    if (name == "conv1x1") return LinearKind::conv1x1;
    if (name == "matmul") return LinearKind::matmul;
    throw Error("unknown linear kind \"" + name + "\" (expected conv1x1 or matmul)");
}

SioNetImpl::SioNetImpl(const SioNetConfig& config, ModelOptions options) : config_(config), options_(options) {
    engine::model::validate(config_);
    const SioNetConfig& c = config_;
    const int64_t d = c.width, p = c.patch_size;

    transformer_ = register_module("transformer", Transformer());
    TransformerImpl& t = *transformer_;
    t.patch_embed = t.register_module("patch_embed", make_conv(d, c.in_channels, p));
    if (c.pos_encoding == engine::model::PosEncoding::learned) {
        t.pos_embed = t.register_parameter("pos_embed", torch::randn({c.patch_tokens(), d}) * 0.02);
    }
    // With pre-norm blocks a road token c w + b reaches attention as LayerNorm(c w + b): a weight-only token
    // would lose |c|, so weight and bias start at the same scale and c turns the token's direction.
    t.road_embed = t.register_module("road_embed", Tensors());
    t.road_embed->weight = t.road_embed->register_parameter("weight", torch::randn({c.road_coefficients, d}) * 0.5);
    t.road_embed->bias = t.road_embed->register_parameter("bias", torch::randn({c.road_coefficients, d}) * 0.5);
    t.blocks = t.register_module("blocks", torch::nn::ModuleList());
    for (int64_t i = 0; i < c.depth; ++i) {
        Block b;
        b->norm1 = b->register_module("norm1", make_layer_norm(d));
        auto attn_module = std::make_shared<torch::nn::Module>();
        b->in_proj = attn_module->register_module("in_proj", make_attention_proj(3 * d, d, true));
        b->out_proj = attn_module->register_module("out_proj", make_attention_proj(d, d, false));
        b->register_module("attn", attn_module);
        b->norm2 = b->register_module("norm2", make_layer_norm(d));
        auto mlp = std::make_shared<torch::nn::Module>();
        b->fc1 = mlp->register_module("fc1", make_affine({c.mlp_hidden, d}, c.mlp_hidden, d));
        b->fc2 = mlp->register_module("fc2", make_affine({d, c.mlp_hidden}, d, c.mlp_hidden));
        b->register_module("mlp", mlp);
        t.blocks->push_back(b);
    }
    if (c.final_norm) t.norm = t.register_module("norm", make_layer_norm(d));

    reducer_ = register_module("reducer", Reducer());
    reducer_->convs = reducer_->register_module("convs", torch::nn::ModuleList());
    int64_t ch = d, s = c.grid_size();
    for (const engine::model::ReducerConv& r : c.reducer_convs) {
        ConvBlock b;
        b->conv = b->register_module("conv", make_conv(r.channels, ch, c.reducer_kernel));
        if (Tensors n = make_norm(c.reducer_norm, r.channels)) b->norm = b->register_module("norm", n);
        reducer_->convs->push_back(b);
        ch = r.channels;
        s = (s - 1) / r.stride + 1;
    }
    const int64_t bs = c.bottleneck_size();
    reducer_->fc = reducer_->register_module(
        "fc", make_affine({c.fusion_channels * bs * bs, ch * s * s}, c.fusion_channels * bs * bs, ch * s * s));

    cnn_enc_ = register_module("cnn_enc", torch::nn::ModuleList());
    ch = c.in_channels;
    for (const int64_t oc : c.encoder_channels) {
        ConvBlock b;
        b->conv = b->register_module("conv", make_conv(oc, ch, c.conv_kernel));
        if (Tensors n = make_norm(c.norm, oc)) b->norm = b->register_module("norm", n);
        cnn_enc_->push_back(b);
        ch = oc;
    }
    decoder_ = register_module("decoder", torch::nn::ModuleList());
    const int64_t blocks = static_cast<int64_t>(c.decoder_channels.size());
    for (int64_t j = 0; j < blocks; ++j) {
        const int64_t ic = engine::model::decoder_in_channels(c, j), oc = c.decoder_channels[j];
        UpBlock b;
        if (c.up_kind == engine::model::UpKind::conv_pixel_shuffle) {
            b->up = b->register_module(
                "up", make_affine({4 * oc, ic, c.up_kernel, c.up_kernel}, 4 * oc, ic * c.up_kernel * c.up_kernel));
        } else {
            // ConvTranspose2d's default: fan_in computed from weight.size(1) * k * k = oc * 4.
            b->up = b->register_module("up", make_affine({ic, oc, 2, 2}, oc, oc * 4));
        }
        if (j + 1 < blocks) {
            if (Tensors n = make_norm(c.norm, oc)) b->norm = b->register_module("norm", n);
        }
        decoder_->push_back(b);
    }
    // Registered last, so that every other tensor draws the same initial values with or without it.
    if (options_.derived_head) {
        const Tensors& up = decoder_->ptr<UpBlockImpl>(static_cast<size_t>(blocks - 1))->up;
        const int64_t fan_in = up->weight.numel() / up->weight.size(0);  // as the up-step's own (both kinds)
        derived_head_ = register_module("derived_head", make_affine(up->weight.sizes(), up->bias.size(0), fan_in));
    }
}

void SioNetImpl::adopt_derived_head() {
    if (!derived_head_) return;
    torch::NoGradGuard no_grad;
    const Tensors& up = decoder_->ptr<UpBlockImpl>(decoder_->size() - 1)->up;
    up->weight.copy_(derived_head_->weight);
    up->bias.copy_(derived_head_->bias);
}

torch::Tensor SioNetImpl::normalize(const torch::Tensor& rgb_nhwc) const {
    const SioNetConfig& c = config_;
    if (rgb_nhwc.dim() != 4 || rgb_nhwc.size(1) != c.image_size || rgb_nhwc.size(2) != c.image_size ||
        rgb_nhwc.size(3) != c.in_channels || rgb_nhwc.scalar_type() != torch::kUInt8) {
        throw Error("SIO-Net input: expected uint8 [N, " + std::to_string(c.image_size) + ", " +
                    std::to_string(c.image_size) + ", " + std::to_string(c.in_channels) + "] tiles");
    }
    const torch::Tensor mean = torch::tensor(std::vector<double>(c.input_mean), torch::kFloat);
    const torch::Tensor inv_std = 1.0 / torch::tensor(std::vector<double>(c.input_std), torch::kFloat);
    // NHWC contiguous permuted to NCHW is exactly the channels_last layout: no copy.
    return ((rgb_nhwc.to(torch::kFloat) / 255.0 - mean) * inv_std).permute({0, 3, 1, 2});
}

torch::Tensor SioNetImpl::act(const torch::Tensor& x, Activation a) const {
    switch (a) {
        case Activation::none: return x;
        case Activation::relu: return torch::relu(x);
        case Activation::leaky_relu: return torch::leaky_relu(x, config_.leaky_slope);
        case Activation::gelu: return torch::gelu(x);
        case Activation::gelu_tanh: return torch::gelu(x, "tanh");
        case Activation::silu: return torch::silu(x);
        case Activation::sigmoid: return torch::sigmoid(x);
    }
    return x;
}

torch::Tensor SioNetImpl::norm(const torch::Tensor& x, const Tensors& t, NormKind kind) const {
    switch (kind) {
        case NormKind::none: return x;
        case NormKind::batch:
            return torch::batch_norm(x, t->weight, t->bias, t->running_mean, t->running_var, is_training(), 0.1,
                                     config_.norm_eps, false);
        case NormKind::group: return torch::group_norm(x, config_.norm_groups, t->weight, t->bias, config_.norm_eps);
        case NormKind::instance: return torch::group_norm(x, x.size(1), t->weight, t->bias, config_.norm_eps);
    }
    return x;
}

// Tokens live as a contiguous [N, T, D] tensor: viewed as [N, D, 1, T] it is a channels_last image, so a
// token-wise Linear is a 1x1 convolution (oneDNN) with the [out, in] weight viewed as [out, in, 1, 1], and
// its output is again [N, T, out] in memory: no copies. torch::linear runs on reference BLAS here, ~20x slower.
// The view must carry exactly the channels_last strides (T D, 1, T D, D): oneDNN takes strides literally,
// and a [N, D, T, 1] view (stride 1 on the size-1 W) passed the contiguity check but gave wrong gradients.
torch::Tensor SioNetImpl::linear(const torch::Tensor& tokens, const Tensors& t) const {
    if (options_.linear == LinearKind::matmul) return torch::linear(tokens, t->weight, t->bias);
    const torch::Tensor image = tokens.contiguous().permute({0, 2, 1}).unsqueeze(2);
    const torch::Tensor w = t->weight.view({t->weight.size(0), t->weight.size(1), 1, 1});
    return torch::conv2d(image, w, t->bias).squeeze(2).permute({0, 2, 1}).contiguous();
}

// qkv [N, T, 3D] -> [N, T, D]. Keys at index >= real_tokens (padding) are masked out.
torch::Tensor SioNetImpl::attention(const torch::Tensor& qkv, int64_t real_tokens) const {
    const int64_t n = qkv.size(0), t = qkv.size(1), d = config_.width, h = config_.heads, dh = d / h;
    const double scale = 1.0 / std::sqrt(static_cast<double>(dh));
    const torch::Tensor q = qkv.slice(2, 0, d) * scale, k = qkv.slice(2, d, 2 * d), v = qkv.slice(2, 2 * d, 3 * d);
    torch::Tensor mask;
    if (real_tokens < t) {
        mask = torch::zeros({t});
        mask.slice(0, real_tokens, t).fill_(-std::numeric_limits<float>::infinity());
    }
    if (options_.attention == AttentionKind::matmul) {
        const auto heads = [&](const torch::Tensor& x) { return x.reshape({n, t, h, dh}).transpose(1, 2); };
        torch::Tensor scores = torch::matmul(heads(q), heads(k).transpose(2, 3));  // [N, H, Tq, Tk]
        if (mask.defined()) scores = scores + mask;
        return torch::matmul(torch::softmax(scores, -1), heads(v)).transpose(1, 2).reshape({n, t, d});
    }
    // Q as a channels_last image [1, N H dh, T, 1] (memory [Tq][N][H][dh]); K as weights [N H Tk, dh, 1, 1]
    // with N H groups gives scores [1, N H Tk, Tq, 1] whose memory is [Tq][N H][Tk], so the softmax runs
    // over contiguous rows; P times V (weights [N H dh, Tk, 1, 1]) gives [Tq][N][H][dh] in memory.
    const torch::Tensor q_image = q.transpose(0, 1).contiguous().view({1, t, 1, n * d}).permute({0, 3, 1, 2});
    const torch::Tensor k_weight =
        k.reshape({n, t, h, dh}).permute({0, 2, 1, 3}).contiguous().view({n * h * t, dh, 1, 1});
    torch::Tensor scores = torch::conv2d(q_image, k_weight, torch::Tensor(), kOnes, kZeros, kOnes, n * h);
    scores = scores.permute({0, 2, 3, 1}).reshape({t, n * h, t});
    if (mask.defined()) scores = scores + mask;
    const torch::Tensor p_image = torch::softmax(scores, -1).view({1, t, 1, n * h * t}).permute({0, 3, 1, 2});
    const torch::Tensor v_weight =
        v.reshape({n, t, h, dh}).permute({0, 2, 3, 1}).contiguous().view({n * h * dh, t, 1, 1});
    const torch::Tensor out = torch::conv2d(p_image, v_weight, torch::Tensor(), kOnes, kZeros, kOnes, n * h);
    return out.permute({0, 2, 3, 1}).reshape({t, n, d}).transpose(0, 1).contiguous();
}

torch::Tensor SioNetImpl::transformer_forward(const torch::Tensor& images, const torch::Tensor& coeffs) {
    const SioNetConfig& c = config_;
    TransformerImpl& tr = *transformer_;
    const int64_t n = images.size(0), d = c.width, g = c.grid_size(), p = c.patch_size;
    // [N, D, g, g] in channels_last is [N][g][g][D] in memory: the patch tokens, t = y g + x, without a copy.
    torch::Tensor patches = torch::conv2d(images, tr.patch_embed->weight, tr.patch_embed->bias, p);
    patches = patches.permute({0, 2, 3, 1}).reshape({n, g * g, d});
    if (tr.pos_embed.defined()) patches = patches + tr.pos_embed;
    const torch::Tensor scale = torch::tensor(std::vector<double>(c.road_coeff_scale), torch::kFloat);
    const torch::Tensor road =
        (coeffs * scale).unsqueeze(2) * tr.road_embed->weight + tr.road_embed->bias;  // [N, R, D]
    const int64_t real = c.tokens();
    int64_t padded = real;
    if (options_.attention == AttentionKind::grouped_conv && options_.token_multiple > 1) {
        padded = (real + options_.token_multiple - 1) / options_.token_multiple * options_.token_multiple;
    }
    std::vector<torch::Tensor> parts{patches, road};
    if (padded > real) parts.push_back(torch::zeros({n, padded - real, d}));
    torch::Tensor x = torch::cat(parts, 1);  // patch tokens first, road tokens last, then padding
    for (const auto& module : *tr.blocks) {
        const BlockImpl& b = *module->as<BlockImpl>();
        const torch::Tensor a = torch::layer_norm(x, {d}, b.norm1->weight, b.norm1->bias, c.ln_eps);
        x = x + linear(attention(linear(a, b.in_proj), real), b.out_proj);
        const torch::Tensor m = torch::layer_norm(x, {d}, b.norm2->weight, b.norm2->bias, c.ln_eps);
        x = x + linear(act(linear(m, b.fc1), c.mlp_activation), b.fc2);
    }
    if (tr.norm) x = torch::layer_norm(x, {d}, tr.norm->weight, tr.norm->bias, c.ln_eps);
    return x;
}

torch::Tensor SioNetImpl::conv_block(const torch::Tensor& x, const ConvBlock& b, int64_t stride, int64_t kernel,
                                     NormKind nk, Activation a) const {
    torch::Tensor y = torch::conv2d(x, b->conv->weight, b->conv->bias, stride, kernel / 2);
    return act(norm(y, b->norm, nk), a);
}

torch::Tensor SioNetImpl::reducer_forward(const torch::Tensor& tokens) {
    const SioNetConfig& c = config_;
    const int64_t g = c.grid_size(), n = tokens.size(0), d = c.width, bs = c.bottleneck_size();
    // [N, P, D] -> [N, g, g, D] contiguous, i.e. [N, D, g, g] in channels_last (tokens_to_image).
    torch::Tensor x = tokens.slice(1, 0, g * g).contiguous().view({n, g, g, d}).permute({0, 3, 1, 2});
    for (size_t i = 0; i < c.reducer_convs.size(); ++i) {
        x = conv_block(x, ConvBlock(reducer_->convs->ptr<ConvBlockImpl>(i)), c.reducer_convs[i].stride,
                       c.reducer_kernel, c.reducer_norm, c.reducer_activation);
    }
    // flatten (C, H, W) + Linear == a valid convolution with the [out, C H W] weight viewed as [out, C, H, W]
    // (oneDNN; measured fastest with this small input in NCHW).
    const torch::Tensor& w = reducer_->fc->weight;
    const torch::Tensor fc_w = w.view({w.size(0), x.size(1), x.size(2), x.size(3)});
    torch::Tensor y =
        act(torch::conv2d(x.contiguous(), fc_w, reducer_->fc->bias), c.reducer_fc_activation);  // [N, F bs bs, 1, 1]
    return channels_last(y.reshape({n, c.fusion_channels, bs, bs}));
}

torch::Tensor SioNetImpl::up_conv(const torch::Tensor& x, const Tensors& up) const {
    const SioNetConfig& c = config_;
    torch::Tensor y;
    if (c.up_kind == engine::model::UpKind::conv_pixel_shuffle) {
        y = pixel_shuffle_channels_last(torch::conv2d(x, up->weight, up->bias, 1, c.up_kernel / 2));
    } else {
        y = torch::conv_transpose2d(x, up->weight, up->bias, 2);
    }
    return channels_last(y);
}

torch::Tensor SioNetImpl::up_block(const torch::Tensor& x, const UpBlock& b, bool last) const {
    const SioNetConfig& c = config_;
    const torch::Tensor y = up_conv(x, b->up);
    if (last) return y;  // logits; output_activation (sigmoid) is applied by the caller / the loss
    return act(norm(y, b->norm, c.norm), c.activation);
}

torch::Tensor SioNetImpl::forward(const torch::Tensor& images, const torch::Tensor& coeffs,
                                  const torch::Tensor& derived) {
    const SioNetConfig& c = config_;
    if (c.output_activation != Activation::sigmoid) {
        throw Error("sio-train: config \"" + c.name + "\" has output_activation " +
                    engine::reference::activation_name(c.output_activation) + "; the trainer needs sigmoid");
    }
    const torch::Tensor x = channels_last(images);
    const torch::Tensor f_t = reducer_forward(transformer_forward(x, coeffs));
    std::vector<torch::Tensor> skips;
    torch::Tensor e = x;
    for (const auto& module : *cnn_enc_) {
        e = conv_block(e, ConvBlock(std::dynamic_pointer_cast<ConvBlockImpl>(module)), 2, c.conv_kernel, c.norm,
                       c.activation);
        skips.push_back(e);
    }
    torch::Tensor y = f_t;
    const int64_t blocks = static_cast<int64_t>(decoder_->size());
    for (int64_t j = 0; j < blocks; ++j) {
        const torch::Tensor in = torch::cat({y, skips[static_cast<size_t>(blocks - 1 - j)]}, 1);
        const bool last = j + 1 == blocks;
        const torch::Tensor pick =
            last && derived_head_ && derived.defined() ? derived.gt(0.5).view({-1, 1, 1, 1}) : torch::Tensor();
        if (pick.defined() && pick.any().item<bool>()) {
            // Both heads over the whole batch, then each sample's own: one more last-layer convolution per batch
            // (~9 % of a lite forward's FLOPs); splitting the batch by head was not tried.
            const torch::Tensor own = up_block(in, UpBlock(decoder_->ptr<UpBlockImpl>(static_cast<size_t>(j))), true);
            return channels_last(torch::where(pick, up_conv(in, derived_head_), own));
        }
        y = up_block(in, UpBlock(decoder_->ptr<UpBlockImpl>(static_cast<size_t>(j))), last);
    }
    return y;
}

std::map<std::string, torch::Tensor> named_tensors(const torch::nn::Module& module) {
    std::map<std::string, torch::Tensor> out;
    for (const auto& item : module.named_parameters()) out[item.key()] = item.value();
    for (const auto& item : module.named_buffers()) out[item.key()] = item.value();
    return out;
}

}  // namespace sio_train
