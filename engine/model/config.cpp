#include "engine/model/config.h"

#include <string>

namespace engine::model {
int64_t SioNetConfig::bottleneck_size() const {
    int64_t s = image_size;
    for (size_t i = 0; i < encoder_channels.size(); ++i) s /= 2;
    return s;
}

SioNetConfig lite_config() { return SioNetConfig{}; }

SioNetConfig paper_config() {
    SioNetConfig c;
    c.name = "paper";
    c.patch_size = 4;
    c.width = 784;
    c.depth = 5;
    c.heads = 8;  // head size 98; the paper gives no count
    c.mlp_hidden = 4 * 784;
    // 64x64 grid -> 4x4 in four stride-2 convolutions, narrowing 784 -> 256 on the way.
    c.reducer_convs = {{512, 2}, {256, 2}, {256, 2}, {256, 2}};
    c.fusion_channels = 256;                          // f_t = (256, 4, 4), as wide as the conv encoder's e5
    c.encoder_channels = {16, 16, 32, 64, 128, 256};  // the lite preset narrows the last two to fit 20 MB

    return c;
}

SioNetConfig preset(std::string_view name) {
    if (name == "lite") return lite_config();
    if (name == "paper") return paper_config();
    throw Error("unknown SIO-Net preset \"" + std::string(name) + "\" (expected lite or paper)");
}

void validate(const SioNetConfig& c) {
    const auto fail = [&](const std::string& what) { throw Error("SIO-Net config \"" + c.name + "\": " + what); };
    const auto positive = [&](int64_t v, const char* field) {
        if (v < 1) fail(std::string(field) + " = " + std::to_string(v) + " must be >= 1");
    };
    positive(c.image_size, "image_size");
    positive(c.in_channels, "in_channels");
    positive(c.road_coefficients, "road_coefficients");
    positive(c.patch_size, "patch_size");
    positive(c.width, "width");
    positive(c.depth, "depth");
    positive(c.heads, "heads");
    positive(c.mlp_hidden, "mlp_hidden");
    positive(c.reducer_kernel, "reducer_kernel");
    positive(c.fusion_channels, "fusion_channels");
    positive(c.conv_kernel, "conv_kernel");
    positive(c.up_kernel, "up_kernel");
    if (static_cast<int64_t>(c.input_mean.size()) != c.in_channels ||
        static_cast<int64_t>(c.input_std.size()) != c.in_channels) {
        fail("input_mean and input_std need in_channels = " + std::to_string(c.in_channels) + " values");
    }
    for (const double s : c.input_std) {
        if (!(s > 0.0)) fail("input_std values must be > 0");
    }
    if (static_cast<int64_t>(c.road_coeff_scale.size()) != c.road_coefficients) {
        fail("road_coeff_scale needs road_coefficients = " + std::to_string(c.road_coefficients) + " values");
    }
    if (c.image_size % c.patch_size != 0) fail("patch_size must divide image_size");
    if (c.width % c.heads != 0) fail("heads must divide width");
    if (!(c.ln_eps > 0.0) || !(c.norm_eps > 0.0)) fail("ln_eps and norm_eps must be > 0");
    if (c.conv_kernel % 2 == 0 || c.reducer_kernel % 2 == 0 || c.up_kernel % 2 == 0) {
        fail("conv_kernel, reducer_kernel and up_kernel must be odd (padding kernel / 2 keeps the size)");
    }
    const size_t blocks = c.encoder_channels.size();
    if (blocks < 1) fail("encoder_channels is empty");
    if (c.image_size % (int64_t{1} << blocks) != 0) {
        fail("image_size must be divisible by 2^" + std::to_string(blocks) + " (one halving per encoder block)");
    }
    if (c.decoder_channels.size() != blocks) {
        fail("decoder_channels needs one entry per encoder block (" + std::to_string(blocks) + "), got " +
             std::to_string(c.decoder_channels.size()));
    }
    for (const int64_t ch : c.encoder_channels) positive(ch, "encoder_channels[]");
    for (const int64_t ch : c.decoder_channels) positive(ch, "decoder_channels[]");
    int64_t s = c.grid_size();
    for (const ReducerConv& r : c.reducer_convs) {
        positive(r.channels, "reducer_convs[].channels");
        positive(r.stride, "reducer_convs[].stride");
        s = (s - 1) / r.stride + 1;
    }
    if (s != c.bottleneck_size()) {
        fail("reducer_convs take the " + std::to_string(c.grid_size()) + "x" + std::to_string(c.grid_size()) +
             " token grid to " + std::to_string(s) + "x" + std::to_string(s) + ", but the conv encoder ends at " +
             std::to_string(c.bottleneck_size()) + "x" + std::to_string(c.bottleneck_size()));
    }
    const auto check_groups = [&](NormKind k, int64_t ch) {
        if (k == NormKind::group && (c.norm_groups < 1 || ch % c.norm_groups != 0)) {
            fail("norm_groups = " + std::to_string(c.norm_groups) + " does not divide " + std::to_string(ch) +
                 " channels");
        }
    };
    for (const int64_t ch : c.encoder_channels) check_groups(c.norm, ch);
    for (size_t j = 0; j + 1 < blocks; ++j) check_groups(c.norm, c.decoder_channels[j]);
    for (const ReducerConv& r : c.reducer_convs) check_groups(c.reducer_norm, r.channels);
}

std::string norm_name(NormKind k) {
    switch (k) {
        case NormKind::none: return "none";
        case NormKind::batch: return "batch";
        case NormKind::group: return "group";
        case NormKind::instance: return "instance";
    }
    return "?";
}

std::string up_kind_name(UpKind k) { return k == UpKind::conv_pixel_shuffle ? "conv_pixel_shuffle" : "conv_transpose"; }

std::string pos_encoding_name(PosEncoding k) { return k == PosEncoding::learned ? "learned" : "none"; }

}  // namespace engine::model
