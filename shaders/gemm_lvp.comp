#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : enable
#extension GL_KHR_shader_subgroup_basic : enable
#extension GL_KHR_shader_subgroup_ballot : enable
// C[b] = act(A[b] x B[b] + bias), fp32, the variant for CPU devices (lavapipe): no shared memory, no barriers
// (lavapipe runs a workgroup on one thread, shared memory is plain memory); operands read as vec4 texels from
// RGBA32F texel buffers (4x faster than scalar loads there); 16 x 16 outputs per invocation; A is fetched once
// per subgroup lane and spread with subgroupBroadcast. See shared/notes/lavapipe.md.
// Layout: row-major with row pitches in vec4 (lda4 >= K/4, ldb4 >= N/4, ldc4 >= N/4); A's columns K..4*lda4 and
// B's rows K..4*K4 are zero (K is padded to a multiple of 4 by the caller). Subgroup size must be 8.
#include "common/activation.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 3) const uint ACT = 0;
layout(constant_id = 4) const uint HAS_BIAS = 1;
#define TMR 2
#define TNV 4
#define TM (8 * TMR)

layout(binding = 0) uniform samplerBuffer At;
layout(binding = 1) uniform samplerBuffer Bt;
layout(binding = 2) uniform samplerBuffer Biast;
layout(std430, binding = 3) writeonly buffer C_ { vec4 C4[]; };
layout(push_constant) uniform PC {
    uint M, N, K4;
    uint lda4, ldb4, ldc4;
    uint strideA4, strideB4, strideC4;  // per batch entry, in vec4
};

void main() {
    const uint sg = gl_LocalInvocationIndex / 8;
    const uint lane = gl_SubgroupInvocationID;
    const uint sgs = gl_WorkGroupSize.x / 8;
    const uint m0 = (gl_WorkGroupID.y * sgs + sg) * TM;
    const uint n0 = gl_WorkGroupID.x * (32 * TNV);
    const uint b = gl_WorkGroupID.z;
    if (m0 >= M) return;  // whole subgroup exits together
    const uint N4 = (N + 3) / 4;
    // Rows past M and columns past N are clamped to valid texels; their results are never stored.
    int arow[TMR];
    [[unroll]] for (int r = 0; r < TMR; r++) arow[r] = int(b * strideA4 + min(m0 + r * 8 + lane, M - 1) * lda4);
    int bcol[TNV];
    [[unroll]] for (int j = 0; j < TNV; j++) bcol[j] = int(b * strideB4 + min(n0 / 4 + j * 8 + lane, N4 - 1));

    vec4 acc[TM][TNV];
    [[unroll]] for (int i = 0; i < TM; i++) [[unroll]] for (int j = 0; j < TNV; j++) acc[i][j] = vec4(0.0);
    for (uint k4 = 0; k4 < K4; k4++) {
        vec4 aL[TMR];
        [[unroll]] for (int r = 0; r < TMR; r++) aL[r] = texelFetch(At, arow[r] + int(k4));
        [[unroll]] for (int u = 0; u < 4; u++) {
            vec4 bv[TNV];
            const int brow = int((k4 * 4 + u) * ldb4);
            [[unroll]] for (int j = 0; j < TNV; j++) bv[j] = texelFetch(Bt, brow + bcol[j]);
            [[unroll]] for (int r = 0; r < TMR; r++) [[unroll]] for (int l = 0; l < 8; l++) {
                const float a = subgroupBroadcast(aL[r][u], l);
                [[unroll]] for (int j = 0; j < TNV; j++) acc[r * 8 + l][j] = fma(vec4(a), bv[j], acc[r * 8 + l][j]);
            }
        }
    }
    vec4 bias[TNV];
    [[unroll]] for (int j = 0; j < TNV; j++) bias[j] = HAS_BIAS != 0 ? texelFetch(Biast, bcol[j] - int(b * strideB4)) : vec4(0.0);
    [[unroll]] for (int i = 0; i < TM; i++) {
        const uint m = m0 + i;
        if (m < M) {
            [[unroll]] for (int j = 0; j < TNV; j++) {
                const uint c4 = n0 / 4 + j * 8 + lane;
                if (c4 < N4) C4[b * strideC4 + m * ldc4 + c4] = sio_activate(acc[i][j] + bias[j], ACT);
            }
        }
    }
}
