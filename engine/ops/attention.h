#pragma once
// Fused multi-head attention with an online softmax (shaders/attention.comp; reference:
// engine/reference/attention.h).
#include "engine/ops/variant.h"
#include "engine/vk/recorder.h"

namespace engine::ops {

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
