// Reference forward of SIO-Net. Trace names (ForwardOptions::trace): "input", "transformer.embed",
// "transformer.blocks.<i>", "transformer.out", "reducer.convs.<i>", "reducer.out", "cnn_enc.<i>",
// "decoder.<j>" (the last one is the output).
#include "engine/model/forward.h"

#include "engine/reference/attention.h"
#include "engine/reference/conv2d.h"
#include "engine/reference/patch_embed.h"
#include "engine/reference/embed.h"
#include "engine/reference/road_tokens.h"
#include "engine/reference/gemm.h"
#include "engine/reference/layout.h"
#include "engine/reference/layernorm.h"
#include "engine/reference/norm.h"

namespace engine::model {
namespace {

using reference::ActivationSpec;
using reference::Tensor;

class Runner {
public:
    Runner(const Weights& w, const ForwardOptions& o) : w_(w), c_(w.config), o_(o) {}

    Tensor run(const TileBatch& tiles) {
        const Tensor x = normalize_input(c_, tiles);
        trace("input", x);
        const Tensor tokens = transformer(x, tiles.road_coeffs);
        const Tensor f_t = reducer(tokens);
        std::vector<Tensor> skips;
        Tensor e = x;
        for (int64_t i = 0; i < static_cast<int64_t>(c_.encoder_channels.size()); ++i) {
            e = conv_block(e, encoder_prefix(i), 2, c_.conv_kernel, c_.norm, c_.activation, "encoder_conv");
            skips.push_back(e);
        }
        return decoder(f_t, skips);
    }

private:
    ActivationSpec act(Activation a) const { return {a, static_cast<float>(c_.leaky_slope)}; }
    const Tensor& p(const std::string& name) const { return w_.at(name); }
    void trace(const std::string& name, const Tensor& t) const {
        if (o_.trace) (*o_.trace)[name] = t;
    }
    void count(const char* kind, double flops) const {
        if (o_.flops) (*o_.flops)[kind] += flops;
    }
    void count_conv(const char* kind, const Tensor& out, const Tensor& w) const {
        count(kind, 2.0 * static_cast<double>(out.numel()) * static_cast<double>(w.dim(1) * w.dim(2) * w.dim(3)));
    }
    Tensor linear(const Tensor& x, const std::string& name, Activation a, const char* kind) const {
        const Tensor& wt = p(name + ".weight");
        count(kind, 2.0 * static_cast<double>(x.numel()) * static_cast<double>(wt.dim(0)));
        return reference::linear(x, wt, &p(name + ".bias"), act(a));
    }

    Tensor norm(const Tensor& x, const std::string& name, NormKind kind) const {
        switch (kind) {
            case NormKind::none: return x;
            case NormKind::batch:
                return reference::batch_norm_inference(x, p(name + ".weight"), p(name + ".bias"),
                                                       p(name + ".running_mean"), p(name + ".running_var"),
                                                       c_.norm_eps);
            case NormKind::group:
                return reference::group_norm(x, c_.norm_groups, p(name + ".weight"), p(name + ".bias"), c_.norm_eps);
            case NormKind::instance:
                return reference::instance_norm(x, p(name + ".weight"), p(name + ".bias"), c_.norm_eps);
        }
        return x;
    }

    // conv (padding kernel / 2) + norm + activation, with the batch norm folded when asked.
    Tensor conv_block(const Tensor& x, const std::string& prefix, int64_t stride, int64_t kernel, NormKind nk,
                      Activation a, const char* kind) const {
        Tensor y;
        if (o_.fold_batch_norm && nk == NormKind::batch) {
            const reference::ConvWeights f = inference_conv(w_, prefix);
            y = reference::conv2d(x, f.weight, &f.bias, stride, kernel / 2, act(a));
            count_conv(kind, y, f.weight);
        } else {
            const Tensor& wt = p(prefix + ".conv.weight");
            y = reference::conv2d(x, wt, &p(prefix + ".conv.bias"), stride, kernel / 2);
            count_conv(kind, y, wt);
            y = norm(y, prefix + ".norm", nk);
            reference::activate_inplace(y, act(a));
        }
        trace(prefix, y);
        return y;
    }

    Tensor transformer(const Tensor& x, std::span<const float> coeffs) const {
        const int64_t n = x.dim(0), d = c_.width;
        const Tensor& pw = p("transformer.patch_embed.weight");
        Tensor patches = reference::patch_embed(x, pw, &p("transformer.patch_embed.bias"));
        count("patch_embed",
              2.0 * static_cast<double>(patches.numel()) * static_cast<double>(pw.dim(1) * pw.dim(2) * pw.dim(3)));
        if (c_.pos_encoding == PosEncoding::learned) reference::add_position_embed(patches, p("transformer.pos_embed"));
        const Tensor road = reference::road_token_embed(
            coeffs, n, c_.road_coeff_scale, p("transformer.road_embed.weight"), p("transformer.road_embed.bias"));
        Tensor h = reference::concat_channels({&patches, &road});  // patch tokens first, road tokens last
        trace("transformer.embed", h);
        for (int64_t i = 0; i < c_.depth; ++i) {
            const std::string q = block_prefix(i);
            Tensor a = reference::layer_norm(h, p(q + ".norm1.weight"), p(q + ".norm1.bias"), c_.ln_eps);
            const int64_t t = a.dim(1);
            count("attn_proj", 2.0 * static_cast<double>(n * t) * static_cast<double>(4 * d * d));
            count("attention", 4.0 * static_cast<double>(n) * static_cast<double>(t * t) * static_cast<double>(d));
            a = reference::multi_head_self_attention(a, p(q + ".attn.in_proj.weight"), &p(q + ".attn.in_proj.bias"),
                                                     p(q + ".attn.out_proj.weight"), &p(q + ".attn.out_proj.bias"),
                                                     c_.heads);
            reference::add_inplace(h, a);
            Tensor m = reference::layer_norm(h, p(q + ".norm2.weight"), p(q + ".norm2.bias"), c_.ln_eps);
            m = linear(m, q + ".mlp.fc1", c_.mlp_activation, "mlp");
            m = linear(m, q + ".mlp.fc2", Activation::none, "mlp");
            reference::add_inplace(h, m);
            trace(q, h);
        }
        if (c_.final_norm)
            h = reference::layer_norm(h, p("transformer.norm.weight"), p("transformer.norm.bias"), c_.ln_eps);
        trace("transformer.out", h);
        return h;
    }

    Tensor reducer(const Tensor& tokens) const {
        const int64_t g = c_.grid_size(), bs = c_.bottleneck_size();
        Tensor x = reference::tokens_to_image(reference::slice_tokens(tokens, 0, c_.patch_tokens()), g, g);
        for (size_t i = 0; i < c_.reducer_convs.size(); ++i) {
            x = conv_block(x, reducer_prefix(static_cast<int64_t>(i)), c_.reducer_convs[i].stride, c_.reducer_kernel,
                           c_.reducer_norm, c_.reducer_activation, "reducer_conv");
        }
        Tensor y = linear(reference::flatten(x), "reducer.fc", c_.reducer_fc_activation, "reducer_fc");
        y = reference::reshape(std::move(y), {x.dim(0), c_.fusion_channels, bs, bs});
        trace("reducer.out", y);
        return y;
    }

    Tensor up_step(const Tensor& x, const std::string& q, bool last) const {
        const bool batch = c_.norm == NormKind::batch && !last;
        Tensor y;
        if ((o_.fold_batch_norm && batch) || (o_.fold_batch_norm && c_.up_kind == UpKind::conv_transpose)) {
            const reference::ConvWeights f = inference_conv(w_, q);
            y = reference::conv2d(x, f.weight, &f.bias, 1, f.weight.dim(2) / 2);
            count_conv("decoder_up", y, f.weight);
            y = reference::pixel_shuffle(y, 2);
            if (!batch && !last) y = norm(y, q + ".norm", c_.norm);
        } else if (c_.up_kind == UpKind::conv_pixel_shuffle) {
            const Tensor& wt = p(q + ".up.weight");
            y = reference::conv2d(x, wt, &p(q + ".up.bias"), 1, c_.up_kernel / 2);
            count_conv("decoder_up", y, wt);
            y = reference::pixel_shuffle(y, 2);
            if (!last) y = norm(y, q + ".norm", c_.norm);
        } else {
            const Tensor& wt = p(q + ".up.weight");
            y = reference::conv_transpose2d(x, wt, &p(q + ".up.bias"), 2, 0);
            count("decoder_up", 2.0 * static_cast<double>(x.numel()) * static_cast<double>(wt.dim(1) * 4));
            if (!last) y = norm(y, q + ".norm", c_.norm);
        }
        reference::activate_inplace(y, act(last ? c_.output_activation : c_.activation));
        return y;
    }

    Tensor decoder(const Tensor& f_t, const std::vector<Tensor>& skips) const {
        const int64_t blocks = static_cast<int64_t>(c_.decoder_channels.size());
        Tensor y = f_t;
        for (int64_t j = 0; j < blocks; ++j) {
            const Tensor in = reference::concat_channels({&y, &skips[static_cast<size_t>(blocks - 1 - j)]});
            y = up_step(in, decoder_prefix(j), j + 1 == blocks);
            trace(decoder_prefix(j), y);
        }
        return y;
    }

    const Weights& w_;
    const SioNetConfig& c_;
    const ForwardOptions& o_;
};

}  // namespace

Tensor normalize_input(const SioNetConfig& c, const TileBatch& tiles) {
    const int64_t n = tiles.count, s = c.image_size, ch = c.in_channels;
    if (n < 0 || static_cast<int64_t>(tiles.rgb_hwc.size()) != n * s * s * ch ||
        static_cast<int64_t>(tiles.road_coeffs.size()) != n * c.road_coefficients) {
        throw Error("SIO-Net input: " + std::to_string(n) + " tiles need " + std::to_string(n * s * s * ch) +
                    " image bytes and " + std::to_string(n * c.road_coefficients) + " coefficients, got " +
                    std::to_string(tiles.rgb_hwc.size()) + " and " + std::to_string(tiles.road_coeffs.size()));
    }
    Tensor x({n, ch, s, s});
    for (int64_t b = 0; b < n; ++b)
        for (int64_t k = 0; k < ch; ++k) {
            const double scale = 1.0 / (255.0 * c.input_std[k]), shift = c.input_mean[k] / c.input_std[k];
            for (int64_t px = 0; px < s * s; ++px) {
                x.data[(b * ch + k) * s * s + px] =
                    static_cast<float>(tiles.rgb_hwc[(b * s * s + px) * ch + k] * scale - shift);
            }
        }
    return x;
}

Tensor forward(const Weights& weights, const TileBatch& tiles, const ForwardOptions& options) {
    return Runner(weights, options).run(tiles);
}

}  // namespace engine::model
