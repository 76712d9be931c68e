#include "engine/session/network.h"

#include "engine/model/params.h"
#include "engine/ops/half.h"
#include "engine/session/session.h"

#include <algorithm>

namespace engine::session {
namespace {

using ops::FeatureLayout;
using ops::FeatureView;
using ops::pad4;

ops::Activation to_ops(model::Activation a, const char* where) {
    switch (a) {
        case model::Activation::none: return ops::Activation::None;
        case model::Activation::relu: return ops::Activation::Relu;
        case model::Activation::gelu: return ops::Activation::Gelu;
        case model::Activation::sigmoid: return ops::Activation::Sigmoid;
        case model::Activation::silu: return ops::Activation::Silu;
        default:
            throw Error(std::string(where) + ": activation " + reference::activation_name(a) +
                        " is not implemented by the Vulkan session");
    }
}

// Map layouts by size (see network.h).
FeatureLayout layout_for(uint32_t res, uint32_t bottleneck) {
    if (res == bottleneck) return FeatureLayout::Nchw;
    return res <= 8 ? FeatureLayout::Nhwc : FeatureLayout::Nchw;
}

FeatureView view(FeatureLayout layout, uint32_t channels, uint32_t res, uint32_t channel_offset = 0) {
    FeatureView v;
    v.layout = layout, v.channels = channels, v.height = res, v.width = res;
    if (layout == FeatureLayout::Nchw) {
        v.cpitch = pad4(res * res);
        v.tile_stride = channels * v.cpitch;
        v.base = channel_offset * v.cpitch;
    } else {
        v.cpitch = pad4(channels);
        v.tile_stride = res * res * v.cpitch;
        v.base = channel_offset;
    }
    return v;
}

// The part [offset, offset + channels) of a wider buffer's view.
FeatureView part(const FeatureView& whole, uint32_t offset, uint32_t channels) {
    FeatureView v = whole;
    v.channels = channels;
    v.base = whole.layout == FeatureLayout::Nchw ? offset * whole.cpitch : offset;
    return v;
}

uint32_t u32(int64_t v) { return static_cast<uint32_t>(v); }

}  // namespace

Network::Network(vk::Context& ctx, const model::Weights& W, uint32_t max_batch, ops::Variant variant, bool half_weights)
    : ctx_(ctx),
      config_(W.config),
      variant_(ops::resolve(variant, ctx.info())),
      half_(half_weights),
      weights_(ctx, VkDeviceSize{64} << 20),
      activations_(ctx, VkDeviceSize{256} << 20) {
    const model::SioNetConfig& c = config_;
    if (max_batch == 0) throw Error("session: max_batch must be at least 1");
    if (c.in_channels != 3 || c.road_coefficients != 3)
        throw Error("session: the Vulkan network needs 3 input channels and 3 road coefficients");
    for (model::NormKind k : {c.norm, c.reducer_norm})
        if (k == model::NormKind::group || k == model::NormKind::instance)
            throw Error("session: group/instance norm is not implemented by the Vulkan session (use batch norm)");
    d_ = u32(c.width), heads_ = u32(c.heads), dh_ = d_ / heads_, dhp_ = pad4(dh_), dq_ = heads_ * dhp_;
    hidden_ = u32(c.mlp_hidden), tokens_ = u32(c.tokens()), patch_tokens_ = u32(c.patch_tokens()),
    grid_ = u32(c.grid_size());
    if (d_ % 4) throw Error("session: the token width must be a multiple of 4");
    max_binding_ = ctx.info().max_storage_buffer_range;
    const uint32_t S = u32(c.image_size), B = u32(c.encoder_channels.size()), bs = u32(c.bottleneck_size());
    const uint32_t rows = max_batch * tokens_;

    // Ops.
    std::array<float, 3> mean{}, sd{}, scale{};
    for (int i = 0; i < 3; ++i)
        mean[i] = float(c.input_mean[i]), sd[i] = float(c.input_std[i]), scale[i] = float(c.road_coeff_scale[i]);
    input_prep_ = std::make_unique<ops::InputPrep>(ctx, mean, sd);
    const bool pos = c.pos_encoding == model::PosEncoding::learned;
    ops::PatchEmbedSpec pe;
    pe.image = view(FeatureLayout::Nchw, 3, S), pe.patch = u32(c.patch_size), pe.width = d_, pe.positions = pos;
    pe.half_weights = half_;
    embed_ = std::make_unique<ops::PatchEmbed>(ctx, pe, variant_);
    // The linear layers' weights are B [in, out]. Gemm refuses fp16 weights on the CPU family and on devices
    // without 16-bit storage (Session turns that into its error).
    auto linear_gemm = [&](ops::Activation act, bool residual) {
        ops::GemmOptions o{act, true, false, residual, ops::GemmOut::RowMajor};
        if (half_) o.half = ops::HalfOperand::B;
        return std::make_unique<ops::Gemm>(ctx, o, variant_);
    };
    gemm_bias_res_ = linear_gemm(ops::Activation::None, true);
    gemm_bias_ = linear_gemm(ops::Activation::None, false);
    gemm_bias_gelu_ = linear_gemm(to_ops(c.mlp_activation, "mlp"), false);
    gemm_fc_ = linear_gemm(to_ops(c.reducer_fc_activation, "reducer.fc"), false);
    road_ = std::make_unique<ops::RoadTokens>(ctx, scale);
    ln_ = std::make_unique<ops::LayerNorm>(ctx, float(c.ln_eps));
    attention_ = std::make_unique<ops::Attention>(ctx, dhp_, dh_, variant_);

    // Transformer weights.
    patch_embed_ =
        linear(W.at("transformer.patch_embed.weight"), W.at("transformer.patch_embed.bias"), 0, false, false);
    if (pos) pos_ = put(W.at("transformer.pos_embed").data);
    road_w_ = put(W.at("transformer.road_embed.weight").data);
    road_b_ = put(W.at("transformer.road_embed.bias").data);
    for (int64_t i = 0; i < c.depth; ++i) {
        const std::string q = model::block_prefix(i);
        Block b;
        b.ln1_g = put(W.at(q + ".norm1.weight").data), b.ln1_b = put(W.at(q + ".norm1.bias").data);
        b.ln2_g = put(W.at(q + ".norm2.weight").data), b.ln2_b = put(W.at(q + ".norm2.bias").data);
        b.qkv = linear(W.at(q + ".attn.in_proj.weight"), W.at(q + ".attn.in_proj.bias"), 0, false, true);
        b.proj = linear(W.at(q + ".attn.out_proj.weight"), W.at(q + ".attn.out_proj.bias"), 0, true, false);
        b.fc1 = linear(W.at(q + ".mlp.fc1.weight"), W.at(q + ".mlp.fc1.bias"), 0, false, false);
        b.fc2 = linear(W.at(q + ".mlp.fc2.weight"), W.at(q + ".mlp.fc2.bias"), 0, false, false);
        blocks_.push_back(std::move(b));
    }
    if (c.final_norm)
        final_g_ = put(W.at("transformer.norm.weight").data), final_b_ = put(W.at("transformer.norm.bias").data);

    // Reducer: the patch tokens as an NHWC grid (road tokens are the last rows of each tile and are skipped).
    FeatureView in;
    in.layout = FeatureLayout::Nhwc, in.channels = d_, in.height = grid_, in.width = grid_;
    in.base = 0, in.tile_stride = tokens_ * d_, in.cpitch = d_;
    uint32_t res = grid_;
    for (size_t i = 0; i < c.reducer_convs.size(); ++i) {
        const auto& rc = c.reducer_convs[i];
        ops::ConvSpec s;
        s.in = in;
        s.geometry = {u32(c.reducer_kernel), u32(rc.stride), u32(c.reducer_kernel / 2)};
        s.out_channels = u32(rc.channels);
        s.act = to_ops(c.reducer_activation, "reducer");
        res = s.geometry.out_h(res);
        s.out = view(layout_for(res, bs), s.out_channels, res);
        add_conv(model::reducer_prefix(static_cast<int64_t>(i)), s,
                 model::inference_conv(W, model::reducer_prefix(static_cast<int64_t>(i))), max_batch);
        reducer_out_.push_back(activations_.allocate(uint64_t(max_batch) * s.out.tile_stride * 4));
        in = s.out;
    }
    if (in.layout != FeatureLayout::Nchw || in.cpitch != res * res)
        throw Error("session: the reducer must end at the bottleneck size with a contiguous map");
    reducer_fc_ = linear(W.at("reducer.fc.weight"), W.at("reducer.fc.bias"), 0, false, false);

    // Decoder inputs: block j reads concat(previous output, encoder block B-1-j) at size bs * 2^j.
    std::vector<FeatureView> concat_views;
    std::vector<uint32_t> first_part;
    for (uint32_t j = 0; j < B; ++j) {
        const uint32_t r = bs << j;
        const uint32_t prev = j == 0 ? u32(c.fusion_channels) : u32(c.decoder_channels[j - 1]);
        const uint32_t ch = prev + u32(c.encoder_channels[B - 1 - j]);
        concat_views.push_back(view(layout_for(r, bs), ch, r));
        concat_stride_.push_back(concat_views.back().tile_stride);
        first_part.push_back(prev);
        concat_.push_back(activations_.allocate(uint64_t(max_batch) * concat_views.back().tile_stride * 4));
    }
    if (u32(c.fusion_channels) * bs * bs != u32(W.at("reducer.fc.bias").numel()))
        throw Error("session: reducer.fc does not produce fusion_channels x bottleneck^2 features");

    // Encoder: block i writes its part of concat_[B-1-i].
    FeatureView x_view = view(FeatureLayout::Nchw, 3, S);
    for (uint32_t i = 0; i < B; ++i) {
        const uint32_t j = B - 1 - i;
        ops::ConvSpec s;
        s.in = i == 0 ? x_view : part(concat_views[j + 1], first_part[j + 1], u32(c.encoder_channels[i - 1]));
        s.geometry = {u32(c.conv_kernel), 2, u32(c.conv_kernel / 2)};
        s.out_channels = u32(c.encoder_channels[i]);
        s.act = to_ops(c.activation, "encoder");
        s.out = part(concat_views[j], first_part[j], s.out_channels);
        add_conv(model::encoder_prefix(i), s, model::inference_conv(W, model::encoder_prefix(i)), max_batch);
    }
    // Decoder: conv to 4 C, PixelShuffle(2) on the way out, into the next block's input (or the output).
    for (uint32_t j = 0; j < B; ++j) {
        const bool last = j + 1 == B;
        const reference::ConvWeights cw = model::inference_conv(W, model::decoder_prefix(j));
        ops::ConvSpec s;
        s.in = concat_views[j];
        s.geometry = {u32(cw.weight.dim(2)), 1, u32(cw.weight.dim(2) / 2)};
        s.out_channels = u32(cw.weight.dim(0));
        s.pixel_shuffle = true;
        s.act = to_ops(last ? c.output_activation : c.activation, "decoder");
        s.out =
            last ? view(FeatureLayout::Nchw, s.out_channels / 4, S) : part(concat_views[j + 1], 0, s.out_channels / 4);
        add_conv(model::decoder_prefix(j), s, cw, max_batch);
    }

    // Token activations.
    x_ = activations_.allocate(uint64_t(max_batch) * x_view.tile_stride * 4);
    if (embed_->scratch_bytes(max_batch)) patches_ = activations_.allocate(embed_->scratch_bytes(max_batch));
    h_ = activations_.allocate(uint64_t(rows) * d_ * 4);
    a_ = activations_.allocate(uint64_t(rows) * d_ * 4);
    qkv_ = activations_.allocate(uint64_t(rows) * 3 * dq_ * 4);
    att_ = activations_.allocate(uint64_t(rows) * dq_ * 4);
    mlp_ = activations_.allocate(uint64_t(rows) * pad4(hidden_) * 4);
    uint64_t scratch = 0;
    for (const auto* list : {&reducer_, &encoder_, &decoder_})
        for (const Conv& cv : *list) scratch = std::max(scratch, cv.op->scratch_bytes(cv.tiles_per_call));
    scratch_ = activations_.allocate(scratch);
    flops_per_tile_ = model::total(model::count_flops(c));
}

vk::BufferSlice Network::put(const std::vector<float>& v) {
    const vk::BufferSlice s = weights_.allocate(std::max<size_t>(v.size(), 4) * 4);
    vk::upload(ctx_, s, v.data(), v.size() * 4);
    return s;
}

vk::BufferSlice Network::put_weights(const std::vector<float>& v) {
    if (!half_) return put(v);
    const std::vector<uint16_t> h = ops::to_half(v);
    const vk::BufferSlice s = weights_.allocate(std::max<size_t>(h.size(), 8) * 2);
    vk::upload(ctx_, s, h.data(), h.size() * 2);
    return s;
}

// torch.nn.Linear weight [out, in] (any trailing dims flattened into in) -> B = W^T [pad4(in), pad4(out)].
// heads_in / heads_out re-space the head dimension to dhp_ = pad4(head width), so each head starts on a vec4:
// qkv outputs (q | k | v, each heads x dh) and the attention projection's inputs.
Network::Linear Network::linear(const reference::Tensor& w, const reference::Tensor& b, uint32_t, bool heads_in,
                                bool heads_out) {
    const uint32_t out = u32(w.dim(0)), in = u32(w.numel() / w.dim(0));
    auto map_in = [&](uint32_t k) { return heads_in ? (k / dh_) * dhp_ + k % dh_ : k; };
    auto map_out = [&](uint32_t o) {
        if (!heads_out) return o;
        const uint32_t part = o / d_, r = o % d_;
        return part * dq_ + (r / dh_) * dhp_ + r % dh_;
    };
    Linear l;
    l.in = heads_in ? dq_ : in;
    l.out = heads_out ? 3 * dq_ : out;
    const uint32_t rows = pad4(l.in), cols = pad4(l.out);
    std::vector<float> packed(size_t(rows) * cols, 0.0f), bias(cols, 0.0f);
    for (uint32_t o = 0; o < out; ++o) {
        for (uint32_t k = 0; k < in; ++k) packed[size_t(map_in(k)) * cols + map_out(o)] = w.data[size_t(o) * in + k];
        bias[map_out(o)] = b.data[o];
    }
    l.w = put_weights(packed);
    l.b = put(bias);
    return l;
}

void Network::add_conv(const std::string& name, const ops::ConvSpec& spec, const reference::ConvWeights& w,
                       uint32_t max_batch) {
    Conv c;
    c.name = name;
    ops::ConvSpec s = spec;
    s.half_weights = half_;
    c.op = std::make_unique<ops::Conv2d>(ctx_, s, variant_);
    const uint64_t one = c.op->scratch_bytes(1);
    if (one > max_binding_)
        throw Error("session: " + name + " needs " + std::to_string(one >> 20) +
                    " MiB of im2col scratch per tile, over "
                    "the device's binding range");
    c.tiles_per_call = static_cast<uint32_t>(std::min<uint64_t>(max_batch, max_binding_ / one));
    c.in_stride = spec.in.tile_stride;
    c.out_stride = spec.out.tile_stride;
    c.w = put_weights(c.op->pack_weights(w.weight.data));
    c.b = put(c.op->pack_bias(w.bias.data));
    std::vector<Conv>& list =
        name.rfind("reducer", 0) == 0 ? reducer_ : (name.rfind("cnn_enc", 0) == 0 ? encoder_ : decoder_);
    list.push_back(std::move(c));
}

}  // namespace engine::session
