#pragma once
// C = epilogue(A x B) in fp32, optionally batched (workgroup z) with per-entry strides. The epilogue adds a bias
// (per column, or per row for convolutions in the weights-as-A form), applies an activation, adds a residual,
// and either stores row-major or scatters through a PixelShuffle(2) (the decoder's up-step).
#include "engine/ops/variant.h"
#include "engine/vk/recorder.h"

#include <memory>

namespace engine::ops {

enum class GemmOut {
    RowMajor,          // C[c_base + b * stride_c + m * ldc + n]
    PixelShuffleNchw,  // rows = 4C conv channels, columns = pixels of an H x ps_w map; out NCHW, channel pitch ldc
    PixelShuffleNhwc,  // rows = pixels (tile * ps_p + y * ps_w + x), columns = 4C channels; out NHWC, pixel pitch ldc
    PixelShuffleRowsNchw,  // rows and columns as PixelShuffleNhwc; out NCHW, channel pitch ldc, tile stride stride_c (batch 1)
    RowsNchw,  // rows = pixels (tile * ps_p + p), columns = channels; out NCHW, channel pitch ldc, tile stride stride_c (batch 1)
};

enum class HalfOperand { None, A, B };

struct GemmOptions {
    Activation act = Activation::None;
    bool bias = true;
    bool bias_per_row = false;  // bias[m] instead of bias[n]
    bool residual = false;      // C += R after the activation (RowMajor only)
    GemmOut out = GemmOut::RowMajor;
    // The operand stored as fp16 (the weights: B for linear layers and pixel-row convs, A for weights x columns),
    // widened to fp32 on load; pitches and offsets stay in elements. The GPU variant only, on devices with 16-bit
    // storage buffers: the fp16 storage path for GPUs (docs/design/engine-network.md).
    HalfOperand half = HalfOperand::None;
};

// Row-major operands; pitches and offsets in floats, multiples of 4. A is M x K (lda >= pad4(K)), B is
// pad4(K) x N (ldb >= pad4(N)), C is M x N (ldc >= pad4(N)); bias has pad4 of its length. A's columns
// K..pad4(K) and B's rows K..pad4(K) must be zero (the padding contract of every engine tensor).
struct GemmArgs {
    uint32_t M = 0, N = 0, K = 0;
    uint32_t lda = 0, ldb = 0, ldc = 0;  // 0 means pad4 of the natural width
    uint32_t batch = 1;
    uint32_t stride_a = 0, stride_b = 0, stride_c = 0;  // floats between batch entries
    uint32_t c_base = 0;                                // floats added to every output index
    uint32_t ldr = 0, stride_r = 0, r_base = 0;         // residual layout (ldr 0 = ldc)
    uint32_t ps_w = 0, ps_p = 0;                        // PixelShuffle: input width; pixel rows: output pixels per tile
};

namespace detail {
class GemmKernel;
}

// Both operands are matrices here; the convolutions that read a map in place instead (the implicit GEMMs) are
// ops of their own (ImplicitConv3x3, PatchEmbed) on the same kernels (detail::GemmKernel, gemm_kernel.h).
class Gemm {
public:
    Gemm(vk::Context& ctx, const GemmOptions& options, Variant variant = Variant::Auto);
    Gemm(vk::Context& ctx, Activation act = Activation::None, bool bias = true, Variant variant = Variant::Auto);
    // residual may be empty unless options.residual; bias may be empty unless options.bias.
    void record(vk::Recorder& rec, const vk::BufferSlice& a, const vk::BufferSlice& b, const vk::BufferSlice& bias,
                const vk::BufferSlice& c, const GemmArgs& args, const char* label = "gemm",
                const vk::BufferSlice& residual = {}) const;
    Variant variant() const;
    static double flops(const GemmArgs& g) { return 2.0 * g.M * g.N * g.K * g.batch; }

private:
    std::shared_ptr<const detail::GemmKernel> kernel_;  // copies share the kernel (its pipelines are cached)
};

}  // namespace engine::ops
