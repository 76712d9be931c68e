#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : enable
// C[b] = epilogue(A[b] x B[b]), fp32, the GPU-style variant: 64 x 64 output tiles staged through shared memory
// in K-steps of 16, 16 x 16 threads with 4 x 4 outputs each. Same layout contract and epilogue as gemm_lvp.comp.
// Correct everywhere; fast only where shared memory is on-chip (real GPUs).
layout(local_size_x_id = 0, local_size_y_id = 1) in;  // 16 x 16
layout(constant_id = 3) const uint ACT = 0;
layout(constant_id = 4) const uint HAS_BIAS = 1;
layout(constant_id = 5) const uint BIAS_PER_ROW = 0;
layout(constant_id = 6) const uint HAS_RES = 0;

// A_F16 / B_F16: that operand (the weights) is stored as fp16 and widened on load; arithmetic stays fp32. The
// fp16 storage path for GPUs (half the weight memory and bandwidth); lavapipe runs it correctly but slower.
#if defined(A_F16) || defined(B_F16)
#extension GL_EXT_shader_16bit_storage : require
#endif
#ifdef A_F16
layout(std430, binding = 0) readonly buffer A_ { float16_t A[]; };
#else
layout(std430, binding = 0) readonly buffer A_ { float A[]; };
#endif
#ifdef B_F16
layout(std430, binding = 1) readonly buffer B_ { float16_t B[]; };
#else
layout(std430, binding = 1) readonly buffer B_ { float B[]; };
#endif
layout(std430, binding = 2) readonly buffer Bias_ { float Bias[]; };
layout(std430, binding = 3) readonly buffer R_ { vec4 R4[]; };
#if defined(PS_NCHW) || defined(PS_NHWC) || defined(PS_ROWS_NCHW) || defined(ROWS_NCHW)
layout(std430, binding = 4) writeonly buffer C_ { float Cf[]; };
#else
layout(std430, binding = 4) writeonly buffer C_ { vec4 C4[]; };
#endif
layout(push_constant) uniform PC {
    uint M, N, K4;
    uint lda4, ldb4, ldc4;
    uint strideA4, strideB4, strideC4;
    uint c_base4;
    uint r_base4, ldr4, strideR4;
    uint ps_w, ps_p;
    uint conv_h, conv_w4, conv_cpitch4;  // gemm_lvp's CONV3 variants only
};
#define LOAD_BIAS4(i) vec4(Bias[(i) * 4], Bias[(i) * 4 + 1], Bias[(i) * 4 + 2], Bias[(i) * 4 + 3])
#define LOAD_BIAS1(i) Bias[i]
#define LOAD_RES4(i) R4[i]
#define STORE4(i, v) C4[i] = (v)
#define STORE1(i, x) Cf[i] = (x)
#include "common/gemm_epilogue.glsl"

#define TS 64
#define KS 16
shared float As[KS][TS + 1];
shared float Bs[KS][TS];

void main() {
    const uint tx = gl_LocalInvocationID.x, ty = gl_LocalInvocationID.y;
    const uint tid = ty * 16 + tx;
    const uint m0 = gl_WorkGroupID.y * TS, n0 = gl_WorkGroupID.x * TS, b = gl_WorkGroupID.z;
    const uint K = K4 * 4, lda = lda4 * 4, ldb = ldb4 * 4;
    const uint aBase = b * strideA4 * 4, bBase = b * strideB4 * 4;
    float acc[4][4];
    [[unroll]] for (int i = 0; i < 4; i++) [[unroll]] for (int j = 0; j < 4; j++) acc[i][j] = 0.0;
    for (uint k0 = 0; k0 < K; k0 += KS) {
        [[unroll]] for (int e = 0; e < 4; e++) {
            const uint idx = tid + e * 256;
            const uint am = idx / KS, ak = idx % KS;
            const uint gm = m0 + am, gk = k0 + ak;
            As[ak][am] = (gm < M && gk < K) ? float(A[aBase + gm * lda + gk]) : 0.0;
            const uint bk = idx / TS, bn = idx % TS;
            const uint gn = n0 + bn, gk2 = k0 + bk;
            Bs[bk][bn] = (gn < ldb && gk2 < K) ? float(B[bBase + gk2 * ldb + gn]) : 0.0;
        }
        barrier();
        [[unroll]] for (uint k = 0; k < KS; k++) {
            float a[4], bb[4];
            [[unroll]] for (int i = 0; i < 4; i++) a[i] = As[k][ty * 4 + i];
            [[unroll]] for (int j = 0; j < 4; j++) bb[j] = Bs[k][tx * 4 + j];
            [[unroll]] for (int i = 0; i < 4; i++) [[unroll]] for (int j = 0; j < 4; j++) acc[i][j] = fma(a[i], bb[j], acc[i][j]);
        }
        barrier();
    }
    const uint c4 = (n0 + tx * 4) / 4;
    if (c4 >= (N + 3) / 4) return;
    [[unroll]] for (int i = 0; i < 4; i++) {
        const uint m = m0 + ty * 4 + i;
        if (m < M) sio_store(b, m, c4, vec4(acc[i][0], acc[i][1], acc[i][2], acc[i][3]), N);
    }
}
