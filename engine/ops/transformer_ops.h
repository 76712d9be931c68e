#pragma once
// The token-level ops of SIO-Net's transformer: input normalization, road-shape tokens, layer norm, and fused
// multi-head attention with an online softmax.
#include "engine/ops/variant.h"
#include "engine/vk/recorder.h"

#include <array>

namespace engine::ops {

// uint8 RGB HWC tiles (bytes packed in words) -> normalized fp32 NCHW [tiles, 3, H, W].
class InputPrep {
public:
    InputPrep(vk::Context& ctx, std::array<float, 3> mean, std::array<float, 3> std);
    void record(vk::Recorder& rec, const vk::BufferSlice& bytes, const vk::BufferSlice& x, uint32_t pixels,
                uint32_t tiles) const;

private:
    std::array<float, 3> mean_, inv_std_;
    const vk::Kernel* kernel_;
};

// h[tile][first_token + k][:] = (coeff[tile][k] * scale[k]) * w[k][:] + b[k][:] for the 3 road coefficients.
class RoadTokens {
public:
    RoadTokens(vk::Context& ctx, std::array<float, 3> scale);
    void record(vk::Recorder& rec, const vk::BufferSlice& coeffs, const vk::BufferSlice& w, const vk::BufferSlice& b,
                const vk::BufferSlice& h, uint32_t width, uint32_t first_token, uint32_t tokens, uint32_t tiles) const;

private:
    std::array<float, 3> scale_;
    const vk::Kernel* kernel_;
};

// Row-wise layer norm over `width` (a multiple of 4) channels.
class LayerNorm {
public:
    LayerNorm(vk::Context& ctx, float eps);
    void record(vk::Recorder& rec, const vk::BufferSlice& x, const vk::BufferSlice& gamma, const vk::BufferSlice& beta,
                const vk::BufferSlice& y, uint32_t rows, uint32_t width, uint32_t ldx = 0, uint32_t ldy = 0) const;

private:
    float eps_;
    const vk::Kernel* kernel_;
};

// softmax(Q K^T / sqrt(dh)) V per head, from a [tiles * tokens, 3 * width] q|k|v buffer into [tiles * tokens,
// width]; head_dim must be a multiple of 4 and at most 128. A head stored wider than it is (zero columns that
// pad it to a vec4) passes its true width as logical_head_dim, which sets the 1/sqrt(dh) scale.
class Attention {
public:
    Attention(vk::Context& ctx, uint32_t head_dim, uint32_t logical_head_dim = 0, Variant variant = Variant::Auto);
    void record(vk::Recorder& rec, const vk::BufferSlice& qkv, const vk::BufferSlice& out, uint32_t tokens,
                uint32_t width, uint32_t heads, uint32_t tiles, const char* label = "attention") const;
    static double flops(uint32_t tokens, uint32_t width, uint32_t tiles) {
        return 4.0 * tokens * tokens * width * tiles;
    }

private:
    uint32_t head_dim_;
    float scale_;
    uint32_t qpl_;  // query rows per invocation (shaders/attention.comp)
    const vk::Kernel* kernel_;
};

}  // namespace engine::ops
