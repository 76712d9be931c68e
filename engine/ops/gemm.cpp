#include "engine/ops/gemm.h"

namespace engine::ops {
namespace {
struct Push {
    uint32_t M, N, K4, lda4, ldb4, ldc4, stride_a4, stride_b4, stride_c4;
};
}  // namespace

Gemm::Gemm(vk::Context& ctx, Activation act, bool bias, Variant variant)
    : variant_(resolve(variant, ctx.info())), has_bias_(bias) {
    vk::KernelDesc d;
    d.push_bytes = sizeof(Push);
    d.spec = {static_cast<uint32_t>(act), bias ? 1u : 0u};
    if (variant_ == Variant::Cpu) {
        d.shader = "gemm_lvp";
        d.bindings = {vk::Binding::TexelF32x4, vk::Binding::TexelF32x4, vk::Binding::TexelF32x4, vk::Binding::Storage};
        d.local_size = {64, 1, 1};
    } else {
        d.shader = "gemm_tiled";
        d.bindings = {vk::Binding::Storage, vk::Binding::Storage, vk::Binding::Storage, vk::Binding::Storage};
        d.local_size = {16, 16, 1};
    }
    kernel_ = &ctx.kernels().get(d);
}

void Gemm::record(vk::Recorder& rec, const vk::BufferSlice& a, const vk::BufferSlice& b, const vk::BufferSlice& bias,
                  const vk::BufferSlice& c, const GemmArgs& g, const char* label) const {
    if (g.M == 0 || g.N == 0 || g.K == 0) return;
    const uint32_t lda = g.lda ? g.lda : pad4(g.K), ldb = g.ldb ? g.ldb : pad4(g.N), ldc = g.ldc ? g.ldc : pad4(g.N);
    if (lda % 4 || ldb % 4 || ldc % 4 || g.stride_a % 4 || g.stride_b % 4 || g.stride_c % 4 || lda < pad4(g.K) ||
        ldb < pad4(g.N) || ldc < pad4(g.N))
        throw vk::Error("Gemm: pitches must be multiples of 4 floats and cover the padded width (M=" +
                        std::to_string(g.M) + " N=" + std::to_string(g.N) + " K=" + std::to_string(g.K) + ")");
    const uint64_t need_a = (uint64_t(g.batch - 1) * g.stride_a + uint64_t(g.M) * lda) * 4;
    const uint64_t need_b = (uint64_t(g.batch - 1) * g.stride_b + uint64_t(pad4(g.K)) * ldb) * 4;
    const uint64_t need_c = (uint64_t(g.batch - 1) * g.stride_c + uint64_t(g.M) * ldc) * 4;
    if (a.size < need_a || b.size < need_b || c.size < need_c || (has_bias_ && bias.size < pad4(g.N) * 4u))
        throw vk::Error("Gemm: a buffer is smaller than its operand (M=" + std::to_string(g.M) + " N=" +
                        std::to_string(g.N) + " K=" + std::to_string(g.K) + ")");
    const Push p{g.M, g.N, pad4(g.K) / 4, lda / 4, ldb / 4, ldc / 4, g.stride_a / 4, g.stride_b / 4, g.stride_c / 4};
    // Without a bias the binding still needs a valid buffer; it is never read.
    const vk::BufferSlice bias_or_any = has_bias_ ? bias : b;
    std::array<uint32_t, 3> groups{};
    if (variant_ == Variant::Cpu) groups = {div_up(g.N, 128), div_up(g.M, 8 * 16), g.batch};
    else groups = {div_up(g.N, 64), div_up(g.M, 64), g.batch};
    rec.dispatch(*kernel_, {a, b, bias_or_any, c}, p, groups, label);
}

}  // namespace engine::ops
