#pragma once
// Unfolds conv receptive fields into a GEMM operand (see shaders/im2col.comp for the exact layouts).
#include "engine/ops/variant.h"
#include "engine/vk/recorder.h"

namespace engine::ops {

enum class FeatureLayout { Nchw, Nhwc };

// Where a feature map lives: x[base + tile * tile_stride + c * cpitch + pixel] (NCHW, cpitch >= H*W) or
// x[base + tile * tile_stride + pixel * cpitch + c] (NHWC, cpitch >= channels), in floats.
struct FeatureView {
    FeatureLayout layout = FeatureLayout::Nchw;
    uint32_t channels = 0, height = 0, width = 0;
    uint32_t base = 0, tile_stride = 0, cpitch = 0;
};

struct ConvGeometry {
    uint32_t kernel = 3, stride = 1, pad = 1;
    uint32_t out_h(uint32_t h) const { return (h + 2 * pad - kernel) / stride + 1; }
    uint32_t out_w(uint32_t w) const { return (w + 2 * pad - kernel) / stride + 1; }
};

class Im2col {
public:
    // p_major: rows are output pixels (all tiles stacked), columns the K = C * k * k taps; otherwise rows are
    // taps and columns pixels, one matrix per tile.
    // The kernel is specialized for one kernel size and output map size (its index arithmetic divides by
    // constants only: CPU devices have no SIMD integer divide).
    Im2col(vk::Context& ctx, FeatureLayout input, bool p_major, uint32_t kernel_size, uint32_t out_h, uint32_t out_w);
    // K-major: out holds tiles x pad4(K) x ld floats, ld >= pad4(OH*OW). P-major: tiles*OH*OW x ld, ld >= pad4(K).
    void record(vk::Recorder& rec, const vk::BufferSlice& x, const FeatureView& view, const ConvGeometry& conv,
                uint32_t tiles, const vk::BufferSlice& out, uint32_t ld, const char* label = "im2col") const;

private:
    FeatureLayout input_;
    bool p_major_;
    uint32_t kernel_size_, out_h_, out_w_;
    const vk::Kernel* kernel_;
};

}  // namespace engine::ops
