#pragma once
// A 2-D convolution (padding, stride, fused bias and activation, optional PixelShuffle(2) on the way out) as
// im2col + one GEMM. Two forms, picked by the output layout:
//   NCHW out: weights are A [OC, K], the unfolded input is B [K, pixels] per tile -> C [OC, pixels]: the form for
//            large maps with few channels (the decoder's last blocks: OC 12..64 over 16k pixels);
//   NHWC out: the unfolded input is A [tiles * pixels, K], weights are B [K, OC] -> C [pixels, OC]: the form for
//            small maps with many channels (4x4 .. 16x16 with 128..512 channels), where pixels per tile are few.
// Reading and writing through FeatureViews makes concatenation free: a layer reads or writes one channel range
// of a shared buffer.
#include "engine/ops/gemm.h"
#include "engine/ops/im2col.h"

#include <vector>

namespace engine::ops {

struct ConvSpec {
    FeatureView in;               // channels, height, width and where they are
    ConvGeometry geometry;
    uint32_t out_channels = 0;    // GEMM output channels (4 C when pixel_shuffle)
    bool pixel_shuffle = false;   // PixelShuffle(2): out is C = out_channels / 4 at 2H x 2W
    Activation act = Activation::None;
    FeatureView out;              // layout and placement of the result (its channels/height/width are derived)
    bool allow_implicit = true;   // let a 3x3 stride-1 NCHW conv skip im2col where the device variant can
};

class Conv2d {
public:
    Conv2d(vk::Context& ctx, const ConvSpec& spec, Variant variant = Variant::Auto);

    // Bytes of the im2col scratch for `tiles` tiles.
    uint64_t scratch_bytes(uint32_t tiles) const;
    // PyTorch weights [OC, IC, k, k] (flattened) -> the GEMM operand this form reads (floats, zero padded).
    std::vector<float> pack_weights(const std::vector<float>& w_oihw) const;
    // PyTorch bias [OC] -> pad4(OC) floats.
    std::vector<float> pack_bias(const std::vector<float>& bias) const;
    uint32_t out_height() const;
    uint32_t out_width() const;
    double flops(uint32_t tiles) const;

    void record(vk::Recorder& rec, const vk::BufferSlice& x, const vk::BufferSlice& weights, const vk::BufferSlice& bias,
                const vk::BufferSlice& scratch, const vk::BufferSlice& y, uint32_t tiles, const char* label = "conv") const;

    // Whether this conv runs as an implicit GEMM (no im2col; CPU devices, 3x3 stride 1 NCHW -> NCHW).
    bool implicit() const { return implicit_; }

private:
    ConvSpec spec_;
    bool implicit_;
    uint32_t oh_, ow_, pixels_, k_;
    Im2col im2col_;
    Gemm gemm_;
};

}  // namespace engine::ops
