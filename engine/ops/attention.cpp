#include "engine/ops/attention.h"

#include "engine/ops/op_util.h"

#include <cmath>

namespace engine::ops {
namespace {
struct AttnPush {
    uint32_t T, d4, ld4, ldo4;
    float scale;
};
constexpr uint32_t kMaxHeadDim4 = 32;  // head widths 4..128: the attention_dh<N> variants of shaders.cmake

// CPU devices: one variant per head width (attention_dh<width / 4>); every one of them exists, checked here.
constexpr bool every_head_width_has_a_variant() {
    for (uint32_t dh4 = 1; dh4 <= kMaxHeadDim4; ++dh4) {
        if (!shaders::has_variant(detail::ShaderName{}.add("attention_dh").add(dh4).view())) return false;
    }
    return true;
}
static_assert(every_head_width_has_a_variant(), "an attention_dh<N> variant is missing from shaders/shaders.cmake");

// The variant for a head width, after checking the width (the kernel is built in the constructor's initializers).
std::string shader(uint32_t head_dim, Variant v) {
    if (head_dim % 4 || head_dim == 0 || head_dim > 4 * kMaxHeadDim4)
        throw vk::Error("Attention: head width " + std::to_string(head_dim) + " must be a multiple of 4 in 4..128");
    return v == Variant::Cpu ? std::string(detail::ShaderName{}.add("attention_dh").add(head_dim / 4).view())
                             : std::string(detail::variant("attention"));
}
}  // namespace

Attention::Attention(vk::Context& ctx, uint32_t head_dim, uint32_t logical_head_dim, Variant variant)
    : head_dim_(head_dim),
      scale_(1.0f / std::sqrt(static_cast<float>(logical_head_dim ? logical_head_dim : head_dim))),
      qpl_(resolve(variant, ctx.info()) == Variant::Cpu ? 12 : 1),  // 12: shaders/attention.comp
      kernel_(&detail::compute_kernel(ctx, shader(head_dim, resolve(variant, ctx.info())),
                                      {vk::Binding::TexelF32x4, vk::Binding::Storage}, sizeof(AttnPush),
                                      {head_dim / 4, qpl_})) {}

void Attention::record(vk::Recorder& rec, const vk::BufferSlice& qkv, const vk::BufferSlice& out, uint32_t tokens,
                       uint32_t width, uint32_t heads, uint32_t tiles, const char* label) const {
    if (heads * head_dim_ != width) throw vk::Error("Attention: heads x head width != width");
    detail::need_bytes(qkv, uint64_t(tiles) * tokens * 3 * width * 4, "Attention q|k|v");
    detail::need_bytes(out, uint64_t(tiles) * tokens * width * 4, "Attention output");
    const AttnPush p{tokens, width / 4, 3 * width / 4, width / 4, scale_};
    const uint32_t invocations = div_up(tokens, 8 * qpl_) * 8;
    rec.dispatch(*kernel_, {qkv, out}, p, {div_up(invocations, detail::kLocal), heads, tiles}, label);
}

}  // namespace engine::ops
