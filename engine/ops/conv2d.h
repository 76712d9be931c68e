#pragma once
// A 2-D convolution (padding, stride, fused bias and activation, optional PixelShuffle(2) on the way out).
// On CPU devices a 3x3 NCHW -> NCHW convolution (stride 1 or 2) runs as a direct kernel (shaders/conv2d_lvp.comp)
// or an implicit GEMM, and a 3x3 convolution over an NHWC map (stride 1 or 2, channels % 4 == 0) as an implicit
// GEMM whose A rows are read from the map (gemm_lvp.comp NHWC3_A); none of these unfolds the input (ConvPath,
// picked by `path` below). Everything else is im2col + one GEMM. The GEMM takes one of two forms:
//   weights x columns: weights are A [OC, K], the unfolded input is B [K, pixels] per tile -> C [OC, pixels], NCHW:
//            the form for large maps with few channels (the decoder's last blocks: OC 12..64 over 16k pixels);
//   pixel rows (NHWC out, or an NHWC input): the input's pixels are A [tiles * pixels, K], weights are B [K, OC]
//            -> C [pixels, OC], stored NHWC or NCHW: the form for small maps with many channels (4x4 .. 16x16 with
//            128..512 channels), where pixels per tile are few.
// Reading and writing through FeatureViews makes concatenation free: a layer reads or writes one channel range
// of a shared buffer.
#include "engine/ops/gemm.h"
#include "engine/ops/im2col.h"

#include <memory>
#include <optional>
#include <vector>

namespace engine::ops {

// How a convolution runs. Auto: Direct where it applies, else Implicit where it applies, else Im2col.
enum class ConvPath { Auto, Im2col, Implicit, Direct };

struct ConvSpec {
    FeatureView in;  // channels, height, width and where they are
    ConvGeometry geometry;
    uint32_t out_channels = 0;   // GEMM output channels (4 C when pixel_shuffle)
    bool pixel_shuffle = false;  // PixelShuffle(2): out is C = out_channels / 4 at 2H x 2W
    Activation act = Activation::None;
    FeatureView out;                 // layout and placement of the result (its channels/height/width are derived)
    ConvPath path = ConvPath::Auto;  // a path that does not apply to the spec falls back as Auto does
    // Weights stored as fp16 (GemmOptions::half; GPU variant only): pack_weights' floats are uploaded through
    // to_half (engine/ops/half.h).
    bool half_weights = false;
};

class ImplicitConv3x3;  // engine/ops/implicit_conv3x3.h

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

    void record(vk::Recorder& rec, const vk::BufferSlice& x, const vk::BufferSlice& weights,
                const vk::BufferSlice& bias, const vk::BufferSlice& scratch, const vk::BufferSlice& y, uint32_t tiles,
                const char* label = "conv") const;

    // The path this conv runs (never Auto).
    ConvPath path() const { return path_; }
    bool implicit() const { return path_ == ConvPath::Implicit; }

private:
    // The direct kernel's plan: output channels per invocation and per dispatch (one 64 KiB weight window).
    struct Direct {
        uint32_t ry = 0, ocb = 0, chunk = 0, local = 0, tasks = 0;  // tasks: (row block, x4) pairs per tile
        uint32_t chunk_floats = 0;  // distance between chunks in the packed weights (alignment-rounded)
        const vk::Kernel* kernel = nullptr;
    };
    void record_direct(vk::Recorder& rec, const vk::BufferSlice& x, const vk::BufferSlice& weights,
                       const vk::BufferSlice& bias, const vk::BufferSlice& y, uint32_t tiles, const char* label) const;

    ConvSpec spec_;
    ConvPath path_;
    uint32_t oh_, ow_, pixels_, k_;
    Im2col im2col_;
    std::optional<Gemm> gemm_;                         // the im2col path
    std::shared_ptr<const ImplicitConv3x3> implicit_;  // the implicit path
    Direct direct_;
};

namespace detail {
// Both maps NCHW, the input's rows, channels and tiles on vec4 boundaries (the direct and implicit kernels read
// input rows 4 pixels at a time).
bool nchw_aligned(const ConvSpec& s);
// The GEMM's rows are pixels (of all tiles) and its columns channels: NHWC outputs, and NHWC inputs also into an
// NCHW map (shuffled up, or down to the 4 x 4 bottleneck).
bool pixel_rows(const ConvSpec& s);
// How the GEMM of a convolution stores its result: bias per row or column, activation, PixelShuffle or NCHW from
// pixel rows, fp16 weights.
GemmOptions conv_gemm_options(const ConvSpec& s);
// The pixel-row GEMM's arguments that do not depend on where its A rows come from (the im2col scratch or the NHWC
// map itself): rows = tiles x output pixels, the output mapping, and the contiguity an NHWC output needs. K unset.
GemmArgs pixel_row_args(const ConvSpec& s, uint32_t oh, uint32_t ow, uint32_t tiles);
}  // namespace detail

}  // namespace engine::ops
