#pragma once
// The GEMM kernels (gemm_lvp.comp on CPU devices, gemm_tiled.comp elsewhere) with every operand mode they have:
// both operands matrices (ops::Gemm), or one of them a feature map read in place, which is how the implicit
// convolutions avoid an unfold (ops::ImplicitConv3x3, ops::PatchEmbed). Internal to engine/ops.
#include "engine/ops/gemm.h"

namespace engine::ops::detail {

// The operand that is not a matrix (CPU variant only):
//   Conv3B: B is an NCHW map and the GEMM an implicit 3x3 convolution (stride 1, padding 1): K = channels x 3 x 4
//           (kx padded to 4, A's fourth tap zero);
//   PatchA: A is an NCHW image and row m of A its m-th P x P patch (row-major over the patch grid), K = (channel,
//           ky, kx); stride_a = the image's tile stride;
//   Nhwc3A: A is an NHWC map and row m of A output pixel m (tile * ps_p + oy * a_ow + ox) of an implicit 3x3
//           convolution (padding 1, stride a_stride): K = 9 x channels in (ky, kx, channel) order, channels % 4 ==
//           0; stride_a = the input's tile stride; batch 1.
enum class MapOperand { None, Conv3B, PatchA, Nhwc3A };

struct MapArgs {
    uint32_t conv_h = 0, conv_w = 0, conv_cpitch = 0;  // Conv3B: the map's height, width (% 4 == 0), channel pitch;
                                                       // PatchA: P (% 4 == 0), the image width, its channel pitch
    uint32_t a_h = 0, a_w = 0, a_pitch = 0, a_stride = 1, a_ow = 0;  // Nhwc3A: the map, its pixel pitch (% 4 == 0),
                                                                     // the stride, the output width
};

class GemmKernel {
public:
    GemmKernel(vk::Context& ctx, const GemmOptions& options, MapOperand map, Variant variant);
    void record(vk::Recorder& rec, const vk::BufferSlice& a, const vk::BufferSlice& b, const vk::BufferSlice& bias,
                const vk::BufferSlice& c, const GemmArgs& args, const MapArgs& map, const char* label,
                const vk::BufferSlice& residual = {}) const;
    Variant variant() const { return variant_; }

private:
    // The gemm_lvp kernel with `subgroups` subgroups (16 rows each) per workgroup, 128 columns (TNV = 4) or 32
    // (the column tail, TNV = 1); built on first use and kept by the context's cache.
    const vk::Kernel& lvp_kernel(uint32_t subgroups, bool tail) const;

    Variant variant_;
    GemmOptions options_;
    MapOperand map_;
    vk::KernelDesc desc_;
    vk::Context* ctx_ = nullptr;
    mutable const vk::Kernel* lvp_[4][2] = {};  // [log2 subgroups][tail]
    const vk::Kernel* kernel_;                  // owned by the context's kernel cache
};

}  // namespace engine::ops::detail
