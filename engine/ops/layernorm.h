#pragma once
// Row-wise layer norm (shaders/layernorm.comp; reference: engine/reference/layernorm.h).
#include "engine/ops/variant.h"
#include "engine/vk/recorder.h"

namespace engine::ops {

// y = (x - mean) / sqrt(var + eps) * gamma + beta over `width` (a multiple of 4) channels of each row; ldx / ldy:
// the rows' pitches in floats (0: width).
class LayerNorm {
public:
    LayerNorm(vk::Context& ctx, float eps);
    void record(vk::Recorder& rec, const vk::BufferSlice& x, const vk::BufferSlice& gamma, const vk::BufferSlice& beta,
                const vk::BufferSlice& y, uint32_t rows, uint32_t width, uint32_t ldx = 0, uint32_t ldy = 0) const;

private:
    float eps_;
    const vk::Kernel* kernel_;
};

}  // namespace engine::ops
