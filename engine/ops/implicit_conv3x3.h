#pragma once
// A 3x3 convolution (padding 1) as an implicit GEMM on CPU devices: the input map is read in place and nothing is
// unfolded (im2col wrote 9 x the input).
//   NCHW input, stride 1: the weights A [OC, IC x 3 x 4] (kx padded to 4) times the map -> NCHW out, optionally
//       through PixelShuffle(2) (gemm_lvp.comp's CONV3_B variants);
//   NHWC input, stride 1 or 2, channels % 4 == 0: output pixels as A rows read from the map times the weights
//       B [(ky, kx, ic), OC] -> pixel rows stored NHWC or NCHW, optionally through PixelShuffle(2) (NHWC3_A).
// Conv2d runs it (ConvPath::Implicit) where it applies and the direct kernel does not. Reference: reference::conv2d
// (engine/reference/conv2d.h); test: tests/engine/ops/implicit_conv3x3_test.cpp.
#include "engine/ops/conv2d.h"
#include "engine/ops/gemm_kernel.h"

#include <vector>

namespace engine::ops {

class ImplicitConv3x3 {
public:
    // Whether the spec can run here on `variant` (resolved: Cpu or Gpu).
    static bool applies(const ConvSpec& spec, Variant variant);
    // Throws vk::Error when it does not apply.
    ImplicitConv3x3(vk::Context& ctx, const ConvSpec& spec, Variant variant = Variant::Auto);

    uint32_t k() const { return k_; }  // the GEMM's K: IC x 12 (NCHW) or IC x 9 (NHWC)
    // PyTorch weights [OC, IC, 3, 3] (flattened) -> the operand this form reads (floats, zero padded).
    std::vector<float> pack_weights(const std::vector<float>& w_oihw) const;
    // x, y as the spec's views; bias pad4(OC) floats.
    void record(vk::Recorder& rec, const vk::BufferSlice& x, const vk::BufferSlice& weights,
                const vk::BufferSlice& bias, const vk::BufferSlice& y, uint32_t tiles,
                const char* label = "conv") const;

private:
    bool nhwc() const { return spec_.in.layout == FeatureLayout::Nhwc; }

    ConvSpec spec_;
    uint32_t oh_, ow_, pixels_, k_;
    detail::GemmKernel gemm_;
};

}  // namespace engine::ops
