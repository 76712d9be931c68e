#pragma once
// C = epilogue(A x B) in fp32, optionally batched (workgroup z) with per-entry strides. The epilogue adds a bias
// (per column, or per row for convolutions in the weights-as-A form), applies an activation, adds a residual,
// and either stores row-major or scatters through a PixelShuffle(2) (the decoder's up-step).
#include "engine/ops/variant.h"
#include "engine/vk/recorder.h"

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
    // B is not a matrix but an NCHW map, and the GEMM is an implicit 3x3 convolution (stride 1, padding 1):
    // K = channels x 3 x 4 (kx padded to 4, A's fourth tap zero). CPU variant only (see gemm_lvp.comp).
    bool conv3 = false;
    // A is not a matrix but an NCHW image, and row m of A is its m-th P x P patch (row-major over the patch
    // grid), K = (channel, ky, kx): the patch embedding without an unfold. conv_h = P (% 4 == 0), conv_w = the
    // image width, conv_cpitch = its channel pitch, stride_a = its tile stride. CPU variant only.
    bool patch_a = false;
    // A is not a matrix but an NHWC map, and row m of A is output pixel m (tile * ps_p + oy * a_ow + ox) of an
    // implicit 3x3 convolution (padding 1, stride a_stride): K = 9 x channels in (ky, kx, channel) order, channels
    // % 4 == 0; stride_a = the input's tile stride, a_pitch its pixel pitch (% 4 == 0); batch 1. CPU variant only.
    bool nhwc3 = false;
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
    uint32_t conv_h = 0, conv_w = 0, conv_cpitch = 0;   // conv3: input map height, width (% 4 == 0), channel pitch
    uint32_t a_h = 0, a_w = 0, a_pitch = 0, a_stride = 1,
             a_ow = 0;  // nhwc3: input map, its pixel pitch, the output width
};

class Gemm {
public:
    Gemm(vk::Context& ctx, const GemmOptions& options, Variant variant = Variant::Auto);
    Gemm(vk::Context& ctx, Activation act = Activation::None, bool bias = true, Variant variant = Variant::Auto);
    // residual may be empty unless options.residual; bias may be empty unless options.bias.
    void record(vk::Recorder& rec, const vk::BufferSlice& a, const vk::BufferSlice& b, const vk::BufferSlice& bias,
                const vk::BufferSlice& c, const GemmArgs& args, const char* label = "gemm",
                const vk::BufferSlice& residual = {}) const;
    Variant variant() const { return variant_; }
    static double flops(const GemmArgs& g) { return 2.0 * g.M * g.N * g.K * g.batch; }

private:
    // The gemm_lvp kernel with `subgroups` subgroups (16 rows each) per workgroup, 128 columns (TNV = 4) or 32
    // (the column tail, TNV = 1); built on first use and kept by the context's cache.
    const vk::Kernel& lvp_kernel(uint32_t subgroups, bool tail) const;

    Variant variant_;
    GemmOptions options_;
    vk::KernelDesc desc_;
    vk::Context* ctx_ = nullptr;
    mutable const vk::Kernel* lvp_[4][2] = {};  // [log2 subgroups][tail]
    const vk::Kernel* kernel_;                  // owned by the context's kernel cache
};

}  // namespace engine::ops
