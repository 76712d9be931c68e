#include "engine/ops/transformer_ops.h"

#include <cmath>

namespace engine::ops {
namespace {
constexpr uint32_t kLocal = 64;

const vk::Kernel& kernel(vk::Context& ctx, const std::string& shader, std::vector<vk::Binding> bindings, uint32_t push,
                         std::vector<uint32_t> spec = {}) {
    vk::KernelDesc d;
    d.shader = shader;
    d.bindings = std::move(bindings);
    d.push_bytes = push;
    d.local_size = {kLocal, 1, 1};
    d.spec = std::move(spec);
    return ctx.kernels().get(d);
}

void need(const vk::BufferSlice& s, uint64_t bytes, const char* what) {
    if (s.size < bytes)
        throw vk::Error(std::string(what) + ": buffer of " + std::to_string(s.size) + " bytes, needs " +
                        std::to_string(bytes));
}

struct InputPush {
    uint32_t hw, tiles;
    float mean[3], inv_std[3];
};
struct RoadPush {
    uint32_t d4, first, tokens, r;
    float scale[3];
};
struct LnPush {
    uint32_t rows, d4, ldx4, ldy4;
    float eps;
};
struct AttnPush {
    uint32_t T, d4, ld4, ldo4;
    float scale;
};
}  // namespace

InputPrep::InputPrep(vk::Context& ctx, std::array<float, 3> mean, std::array<float, 3> std)
    : mean_(mean),
      kernel_(&kernel(ctx, "input_prep", {vk::Binding::Storage, vk::Binding::Storage}, sizeof(InputPush))) {
    for (int c = 0; c < 3; ++c) inv_std_[c] = 1.0f / std[c];
}

void InputPrep::record(vk::Recorder& rec, const vk::BufferSlice& bytes, const vk::BufferSlice& x, uint32_t pixels,
                       uint32_t tiles) const {
    need(bytes, uint64_t(tiles) * pixels * 3, "InputPrep input");
    need(x, uint64_t(tiles) * pixels * 3 * 4, "InputPrep output");
    const InputPush p{pixels, tiles, {mean_[0], mean_[1], mean_[2]}, {inv_std_[0], inv_std_[1], inv_std_[2]}};
    rec.dispatch(*kernel_, {bytes, x}, p, {div_up(div_up(pixels, 4), kLocal), tiles, 1}, "input_prep");
}

RoadTokens::RoadTokens(vk::Context& ctx, std::array<float, 3> scale)
    : scale_(scale),
      kernel_(&kernel(ctx, "road_tokens",
                      {vk::Binding::Storage, vk::Binding::Storage, vk::Binding::Storage, vk::Binding::Storage},
                      sizeof(RoadPush))) {}

void RoadTokens::record(vk::Recorder& rec, const vk::BufferSlice& coeffs, const vk::BufferSlice& w,
                        const vk::BufferSlice& b, const vk::BufferSlice& h, uint32_t width, uint32_t first,
                        uint32_t tokens, uint32_t tiles) const {
    if (width % 4) throw vk::Error("RoadTokens: width must be a multiple of 4");
    need(coeffs, uint64_t(tiles) * 3 * 4, "RoadTokens coefficients");
    need(h, uint64_t(tiles) * tokens * width * 4, "RoadTokens tokens");
    const RoadPush p{width / 4, first, tokens, 3, {scale_[0], scale_[1], scale_[2]}};
    rec.dispatch(*kernel_, {coeffs, w, b, h}, p, {div_up(width / 4, kLocal), 3, tiles}, "road_tokens");
}

LayerNorm::LayerNorm(vk::Context& ctx, float eps)
    : eps_(eps),
      kernel_(&kernel(ctx, "layernorm",
                      {vk::Binding::TexelF32x4, vk::Binding::TexelF32x4, vk::Binding::TexelF32x4, vk::Binding::Storage},
                      sizeof(LnPush))) {}

void LayerNorm::record(vk::Recorder& rec, const vk::BufferSlice& x, const vk::BufferSlice& gamma,
                       const vk::BufferSlice& beta, const vk::BufferSlice& y, uint32_t rows, uint32_t width,
                       uint32_t ldx, uint32_t ldy) const {
    if (width % 4) throw vk::Error("LayerNorm: width must be a multiple of 4");
    ldx = ldx ? ldx : width;
    ldy = ldy ? ldy : width;
    need(x, uint64_t(rows) * ldx * 4, "LayerNorm input");
    need(y, uint64_t(rows) * ldy * 4, "LayerNorm output");
    const LnPush p{rows, width / 4, ldx / 4, ldy / 4, eps_};
    rec.dispatch(*kernel_, {x, gamma, beta, y}, p, {div_up(rows, kLocal), 1, 1}, "layernorm");
}

Attention::Attention(vk::Context& ctx, uint32_t head_dim, uint32_t logical_head_dim, Variant variant)
    : head_dim_(head_dim),
      scale_(1.0f / std::sqrt(static_cast<float>(logical_head_dim ? logical_head_dim : head_dim))),
      qpl_(resolve(variant, ctx.info()) == Variant::Cpu ? 12 : 1),  // 12: shaders/attention.comp
      kernel_(&kernel(ctx,
                      resolve(variant, ctx.info()) == Variant::Cpu ? "attention_dh" + std::to_string(head_dim / 4)
                                                                   : std::string("attention"),
                      {vk::Binding::TexelF32x4, vk::Binding::Storage}, sizeof(AttnPush), {head_dim / 4, qpl_})) {
    if (head_dim % 4 || head_dim == 0 || head_dim > 128)
        throw vk::Error("Attention: head width " + std::to_string(head_dim) + " must be a multiple of 4 in 4..128");
}

void Attention::record(vk::Recorder& rec, const vk::BufferSlice& qkv, const vk::BufferSlice& out, uint32_t tokens,
                       uint32_t width, uint32_t heads, uint32_t tiles, const char* label) const {
    if (heads * head_dim_ != width) throw vk::Error("Attention: heads x head width != width");
    need(qkv, uint64_t(tiles) * tokens * 3 * width * 4, "Attention q|k|v");
    need(out, uint64_t(tiles) * tokens * width * 4, "Attention output");
    const AttnPush p{tokens, width / 4, 3 * width / 4, width / 4, scale_};
    const uint32_t invocations = div_up(tokens, 8 * qpl_) * 8;
    rec.dispatch(*kernel_, {qkv, out}, p, {div_up(invocations, kLocal), heads, tiles}, label);
}

}  // namespace engine::ops
