#include "engine/model/params.h"

namespace engine::model {
namespace {

using reference::Shape;

class ListBuilder {
public:
    void add(std::string name, Shape shape, ParamRole role, int64_t fan_in = 1, bool trainable = true) {
        list_.push_back({std::move(name), std::move(shape), role, fan_in, trainable});
    }
    void conv(const std::string& p, int64_t oc, int64_t ic, int64_t k) {
        add(p + ".weight", {oc, ic, k, k}, ParamRole::conv_weight, ic * k * k);
        add(p + ".bias", {oc}, ParamRole::conv_bias, ic * k * k);
    }
    void linear(const std::string& p, int64_t out, int64_t in) {
        add(p + ".weight", {out, in}, ParamRole::linear_weight, in);
        add(p + ".bias", {out}, ParamRole::linear_bias, in);
    }
    void layer_norm(const std::string& p, int64_t c) {
        add(p + ".weight", {c}, ParamRole::norm_weight);
        add(p + ".bias", {c}, ParamRole::norm_bias);
    }
    void norm(const std::string& p, NormKind kind, int64_t c) {
        if (kind == NormKind::none) return;
        add(p + ".weight", {c}, ParamRole::norm_weight);
        add(p + ".bias", {c}, ParamRole::norm_bias);
        if (kind == NormKind::batch) {
            add(p + ".running_mean", {c}, ParamRole::bn_running_mean, 1, false);
            add(p + ".running_var", {c}, ParamRole::bn_running_var, 1, false);
        }
    }
    std::vector<ParamSpec> take() { return std::move(list_); }

private:
    std::vector<ParamSpec> list_;
};

double conv_flops(int64_t out_h, int64_t out_w, int64_t oc, int64_t ic, int64_t k) {
    return 2.0 * static_cast<double>(out_h * out_w) * static_cast<double>(oc * ic * k * k);
}

}  // namespace

std::string block_prefix(int64_t i) { return "transformer.blocks." + std::to_string(i); }
std::string reducer_prefix(int64_t i) { return "reducer.convs." + std::to_string(i); }
std::string encoder_prefix(int64_t i) { return "cnn_enc." + std::to_string(i); }
std::string decoder_prefix(int64_t j) { return "decoder." + std::to_string(j); }

int64_t decoder_in_channels(const SioNetConfig& c, int64_t j) {
    const int64_t n = static_cast<int64_t>(c.encoder_channels.size());
    if (j == 0) return c.fusion_channels + c.encoder_channels.back();
    return c.decoder_channels[j - 1] + c.encoder_channels[n - 1 - j];
}

std::vector<ParamSpec> parameter_list(const SioNetConfig& c) {
    validate(c);
    ListBuilder b;
    const int64_t d = c.width, p = c.patch_size;
    b.add("transformer.patch_embed.weight", {d, c.in_channels, p, p}, ParamRole::conv_weight, c.in_channels * p * p);
    b.add("transformer.patch_embed.bias", {d}, ParamRole::conv_bias, c.in_channels * p * p);
    if (c.pos_encoding == PosEncoding::learned)
        b.add("transformer.pos_embed", {c.patch_tokens(), d}, ParamRole::pos_embed);
    b.add("transformer.road_embed.weight", {c.road_coefficients, d}, ParamRole::road_embed_weight);
    b.add("transformer.road_embed.bias", {c.road_coefficients, d}, ParamRole::road_embed_bias);
    for (int64_t i = 0; i < c.depth; ++i) {
        const std::string q = block_prefix(i);
        b.layer_norm(q + ".norm1", d);
        b.linear(q + ".attn.in_proj", 3 * d, d);
        b.linear(q + ".attn.out_proj", d, d);
        b.layer_norm(q + ".norm2", d);
        b.linear(q + ".mlp.fc1", c.mlp_hidden, d);
        b.linear(q + ".mlp.fc2", d, c.mlp_hidden);
    }
    if (c.final_norm) b.layer_norm("transformer.norm", d);

    int64_t ch = d, s = c.grid_size();
    for (size_t i = 0; i < c.reducer_convs.size(); ++i) {
        const ReducerConv& r = c.reducer_convs[i];
        b.conv(reducer_prefix(static_cast<int64_t>(i)) + ".conv", r.channels, ch, c.reducer_kernel);
        b.norm(reducer_prefix(static_cast<int64_t>(i)) + ".norm", c.reducer_norm, r.channels);
        ch = r.channels;
        s = (s - 1) / r.stride + 1;
    }
    const int64_t bs = c.bottleneck_size();
    b.linear("reducer.fc", c.fusion_channels * bs * bs, ch * s * s);

    ch = c.in_channels;
    for (size_t i = 0; i < c.encoder_channels.size(); ++i) {
        b.conv(encoder_prefix(static_cast<int64_t>(i)) + ".conv", c.encoder_channels[i], ch, c.conv_kernel);
        b.norm(encoder_prefix(static_cast<int64_t>(i)) + ".norm", c.norm, c.encoder_channels[i]);
        ch = c.encoder_channels[i];
    }
    const int64_t blocks = static_cast<int64_t>(c.decoder_channels.size());
    for (int64_t j = 0; j < blocks; ++j) {
        const int64_t ic = decoder_in_channels(c, j), oc = c.decoder_channels[j];
        const std::string q = decoder_prefix(j);
        if (c.up_kind == UpKind::conv_pixel_shuffle) {
            const int64_t k = c.up_kernel;
            b.add(q + ".up.weight", {4 * oc, ic, k, k}, ParamRole::up_weight, ic * k * k);
            b.add(q + ".up.bias", {4 * oc}, ParamRole::up_bias, ic * k * k);
        } else {
            b.add(q + ".up.weight", {ic, oc, 2, 2}, ParamRole::up_weight, ic);
            b.add(q + ".up.bias", {oc}, ParamRole::up_bias, ic);
        }
        if (j + 1 < blocks) b.norm(q + ".norm", c.norm, oc);
    }
    return b.take();
}

int64_t parameter_count(const SioNetConfig& c) {
    int64_t n = 0;
    for (const ParamSpec& p : parameter_list(c)) {
        if (p.trainable) n += reference::numel_of(p.shape);
    }
    return n;
}

FlopCount count_flops(const SioNetConfig& c) {
    validate(c);
    FlopCount f;
    const double d = static_cast<double>(c.width), t = static_cast<double>(c.tokens());
    const int64_t g = c.grid_size();
    f["patch_embed"] = conv_flops(g, g, c.width, c.in_channels, c.patch_size);
    f["attn_proj"] = c.depth * 2.0 * t * 4.0 * d * d;
    f["attention"] = c.depth * 2.0 * 2.0 * t * t * d;  // Q K^T and P V, all heads together
    f["mlp"] = c.depth * 2.0 * t * 2.0 * d * static_cast<double>(c.mlp_hidden);
    int64_t ch = c.width, s = g;
    f["reducer_conv"] = 0.0;
    for (const ReducerConv& r : c.reducer_convs) {
        s = (s - 1) / r.stride + 1;
        f["reducer_conv"] += conv_flops(s, s, r.channels, ch, c.reducer_kernel);
        ch = r.channels;
    }
    const int64_t bs = c.bottleneck_size();
    f["reducer_fc"] = 2.0 * static_cast<double>(ch * s * s) * static_cast<double>(c.fusion_channels * bs * bs);
    ch = c.in_channels;
    s = c.image_size;
    f["encoder_conv"] = 0.0;
    for (const int64_t oc : c.encoder_channels) {
        s /= 2;
        f["encoder_conv"] += conv_flops(s, s, oc, ch, c.conv_kernel);
        ch = oc;
    }
    f["decoder_up"] = 0.0;
    s = bs;
    for (int64_t j = 0; j < static_cast<int64_t>(c.decoder_channels.size()); ++j) {
        const int64_t ic = decoder_in_channels(c, j), oc = c.decoder_channels[j];
        f["decoder_up"] += c.up_kind == UpKind::conv_pixel_shuffle ? conv_flops(s, s, 4 * oc, ic, c.up_kernel)
                                                                   : conv_flops(s, s, 4 * oc, ic, 1);
        s *= 2;
    }
    return f;
}

double total(const FlopCount& flops) {
    double sum = 0.0;
    for (const auto& [name, v] : flops) sum += v;
    return sum;
}

}  // namespace engine::model
