#include "engine/ops/layernorm.h"

#include "engine/ops/op_util.h"

namespace engine::ops {
namespace {
struct LnPush {
    uint32_t rows, d4, ldx4, ldy4;
    float eps;
};
}  // namespace

LayerNorm::LayerNorm(vk::Context& ctx, float eps)
    : eps_(eps),
      kernel_(&detail::compute_kernel(
          ctx, std::string(detail::variant("layernorm")),
          {vk::Binding::TexelF32x4, vk::Binding::TexelF32x4, vk::Binding::TexelF32x4, vk::Binding::Storage},
          sizeof(LnPush))) {}

void LayerNorm::record(vk::Recorder& rec, const vk::BufferSlice& x, const vk::BufferSlice& gamma,
                       const vk::BufferSlice& beta, const vk::BufferSlice& y, uint32_t rows, uint32_t width,
                       uint32_t ldx, uint32_t ldy) const {
    if (width % 4) throw vk::Error("LayerNorm: width must be a multiple of 4");
    ldx = ldx ? ldx : width;
    ldy = ldy ? ldy : width;
    detail::need_bytes(x, uint64_t(rows) * ldx * 4, "LayerNorm input");
    detail::need_bytes(y, uint64_t(rows) * ldy * 4, "LayerNorm output");
    const LnPush p{rows, width / 4, ldx / 4, ldy / 4, eps_};
    rec.dispatch(*kernel_, {x, gamma, beta, y}, p, {div_up(rows, detail::kLocal), 1, 1}, "layernorm");
}

}  // namespace engine::ops
