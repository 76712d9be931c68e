#pragma once
// C = act(A x B + bias) in fp32, optionally batched (blockIdx z) with per-entry strides.
#include "engine/ops/variant.h"
#include "engine/vk/recorder.h"

namespace engine::ops {

// Row-major operands; pitches are in floats and multiples of 4. A is M x K (lda >= pad4(K)), B is
// pad4(K) x N (ldb >= pad4(N)), C is M x N (ldc >= pad4(N)), bias has pad4(N) floats. A's columns K..pad4(K) and
// B's rows K..pad4(K) must be zero (they are part of the padding contract of every engine tensor).
struct GemmArgs {
    uint32_t M = 0, N = 0, K = 0;
    uint32_t lda = 0, ldb = 0, ldc = 0;  // 0 means pad4 of the natural width
    uint32_t batch = 1;
    uint32_t stride_a = 0, stride_b = 0, stride_c = 0;  // floats between batch entries (multiples of 4)
};

class Gemm {
public:
    Gemm(vk::Context& ctx, Activation act = Activation::None, bool bias = true, Variant variant = Variant::Auto);
    void record(vk::Recorder& rec, const vk::BufferSlice& a, const vk::BufferSlice& b, const vk::BufferSlice& bias,
                const vk::BufferSlice& c, const GemmArgs& args, const char* label = "gemm") const;
    Variant variant() const { return variant_; }
    static double flops(const GemmArgs& g) { return 2.0 * g.M * g.N * g.K * g.batch; }

private:
    Variant variant_;
    bool has_bias_;
    const vk::Kernel* kernel_;  // owned by the context's kernel cache
};

}  // namespace engine::ops
