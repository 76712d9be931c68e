#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : enable
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_KHR_shader_subgroup_basic : enable
// C[b] = epilogue(A[b] x B[b]), fp32, the variant for CPU devices (lavapipe): no shared memory, no barriers
// (lavapipe runs a workgroup on one thread; shared memory is plain memory there); operands read as vec4 texels
// from RGBA32F texel buffers (4x faster than scalar loads there); 16 x 16 outputs per invocation; A's 16 rows are
// fetched at lane-uniform addresses (docs/design/engine-network.md, "What llvmpipe 22.3 makes of our shaders").
// Layout: row-major, pitches in vec4 (lda4, ldb4, ldc4); A's columns K..4*K4 and B's rows K..4*K4 are zero.
// The subgroup size must be 8 (lavapipe's fixed size; ops::resolve picks this variant only then).
layout(local_size_x_id = 0) in;
layout(constant_id = 3) const uint ACT = 0;
layout(constant_id = 4) const uint HAS_BIAS = 1;
layout(constant_id = 5) const uint BIAS_PER_ROW = 0;
layout(constant_id = 6) const uint HAS_RES = 0;
// TNV: vec4 columns per lane, 32 * TNV output columns per workgroup. 4 normally; the host dispatches a column
// tail narrower than 128 with TNV = 1 (n_base4 = where it starts) so that it is not computed 128 wide.
layout(constant_id = 7) const int TNV = 4;
#define TM 16  // output rows per invocation (lane-uniform A rows)

layout(binding = 0) uniform samplerBuffer At;
layout(binding = 1) uniform samplerBuffer Bt;
layout(binding = 2) uniform samplerBuffer Biast;
layout(binding = 3) uniform samplerBuffer Rt;
#if defined(PS_NCHW) || defined(PS_NHWC) || defined(PS_ROWS_NCHW) || defined(ROWS_NCHW)
layout(std430, binding = 4) writeonly buffer C_ { float Cf[]; };
#else
layout(std430, binding = 4) writeonly buffer C_ { u64vec2 C8[]; };
#endif
layout(push_constant) uniform PC {
    uint M, N, K4;
    uint lda4, ldb4, ldc4;
    uint strideA4, strideB4, strideC4;  // per batch entry (workgroup z), in vec4
    uint c_base4;                       // output offset, in vec4
    uint r_base4, ldr4, strideR4;       // residual layout, in vec4
    uint ps_w, ps_p;                    // pixel-shuffle geometry (PS variants)
    uint conv_h, conv_w4, conv_cpitch4; // CONV3 variants: input map height, width / 4, channel pitch / 4
    uint n_base4;                       // first output column of this dispatch, in vec4
    // NHWC3_A: the input map of an implicit 3x3 convolution over NHWC features (height, width, pixel pitch / 4,
    // channels / 4, stride) and the output map's width (ps_p: its pixels per tile); strideA4 is the input tile stride.
    uint a_h, a_w, a_pitch4, a_ic4, a_stride, a_ow;
};
#define LOAD_BIAS4(i) texelFetch(Biast, int(i))
#define LOAD_BIAS1(i) texelFetch(Biast, int((i) >> 2))[(i) & 3u]
#define LOAD_RES4(i) texelFetch(Rt, int(i))
#define STORE4(i, v) C8[i] = sio_pack64(v)
#define STORE1(i, x) Cf[i] = (x)
#include "common/pack64.glsl"
#include "common/gemm_epilogue.glsl"

void main() {
    const uint sg = gl_LocalInvocationIndex / 8;
    const uint lane = gl_SubgroupInvocationID;
    const uint sgs = gl_WorkGroupSize.x / 8;
    const uint m0 = (gl_WorkGroupID.y * sgs + sg) * TM;
    const uint n0 = n_base4 * 4 + gl_WorkGroupID.x * (32 * uint(TNV));
    const uint b = gl_WorkGroupID.z;
    if (m0 >= M) return;  // the whole subgroup exits together
    const uint N4 = (N + 3) / 4;
    // Rows past M and columns past N are clamped to valid texels; their results are never stored.
    // A's rows are read at lane-uniform addresses: every lane fetches the same 16 texels (one per row) and takes
    // its scalars from them; a subgroupBroadcast is an 8-step loop on llvmpipe 22.3 (it looks for an active lane).
    int arow[TM];
#ifdef PATCH_A
    // A is the NCHW image and row m its m-th conv_h x conv_h patch (a grid of G patches per row); K4 steps walk
    // (channel, ky, kx4) by counters - no divides in the loop (llvmpipe has no SIMD integer divide).
    const uint P4 = conv_h / 4, G = conv_w4 / P4;
    [[unroll]] for (int r = 0; r < TM; r++) {
        const uint m = min(m0 + r, M - 1);
        arow[r] = int(b * strideA4 + (m / G) * conv_h * conv_w4 + (m % G) * P4);
    }
    uint pkx4 = 0, pky = 0;
    int aoff = 0;
#elif defined(NHWC3_A)
    // A is never materialised: row m is output pixel (tile, oy, ox) of a 3x3 convolution (padding 1) over an NHWC
    // map, and K runs over (ky, kx, channel): one k4 step is 4 channels of one input pixel, a single texel. The
    // divisions happen once here; the loop walks (channel4, kx, ky) by counters.
    int ty[TM], tx[TM];
    [[unroll]] for (int r = 0; r < TM; r++) {
        const uint m = min(m0 + r, M - 1), tile = m / ps_p, p = m % ps_p;
        ty[r] = int((p / a_ow) * a_stride) - 1;
        tx[r] = int((p % a_ow) * a_stride) - 1;
        arow[r] = int(tile * strideA4);
    }
    uint pic4 = 0, pkx = 0, pky = 0;
    int aaddr[TM];
    bool aok[TM];
    // The texel of tap (pky, pkx) for each row, or "padding" (out-of-map taps read as zero).
#define NHWC3_TAP()                                                                                                  \
    [[unroll]] for (int r = 0; r < TM; r++) {                                                                        \
        const int iy = ty[r] + int(pky), ix = tx[r] + int(pkx);                                                      \
        aok[r] = iy >= 0 && iy < int(a_h) && ix >= 0 && ix < int(a_w);                                               \
        aaddr[r] = arow[r] + (clamp(iy, 0, int(a_h) - 1) * int(a_w) + clamp(ix, 0, int(a_w) - 1)) * int(a_pitch4); \
    }
    NHWC3_TAP()
#else
    [[unroll]] for (int r = 0; r < TM; r++) arow[r] = int(b * strideA4 + min(m0 + r, M - 1) * lda4);
#endif
    int bcol[TNV];
    [[unroll]] for (int j = 0; j < TNV; j++) bcol[j] = int(b * strideB4 + min(n0 / 4 + j * 8 + lane, N4 - 1));
#ifdef CONV3
    // Implicit 3x3 convolution (stride 1, padding 1, NCHW): B is never materialised. K runs over (ic, ky, kx)
    // with kx padded to 4 (A's fourth tap is zero), so one k4 step is one input row segment: the texels left of,
    // at and right of the 4 output pixels give the three shifted vec4s. Column c4 of the output is pixel group
    // (oy, ox4) of the map; B's base (b * strideB4) is the input tile, conv_cpitch4 its channel pitch.
    int cy[TNV], cx[TNV];
    [[unroll]] for (int j = 0; j < TNV; j++) {
        const uint c4 = min(n0 / 4 + j * 8 + lane, N4 - 1);
        cy[j] = int(c4 / conv_w4);
        cx[j] = int(c4 % conv_w4);
    }
#endif

    vec4 acc[TM][TNV];
    [[unroll]] for (int i = 0; i < TM; i++) [[unroll]] for (int j = 0; j < TNV; j++) acc[i][j] = vec4(0.0);
    for (uint k4 = 0; k4 < K4; k4++) {
        vec4 aL[TM];  // aL[i][u]: A[m0 + i][4 k4 + u]
#ifdef PATCH_A
        [[unroll]] for (int r = 0; r < TM; r++) aL[r] = texelFetch(At, arow[r] + aoff);
        aoff++;
        if (++pkx4 == P4) {
            pkx4 = 0;
            aoff += int(conv_w4 - P4);
            if (++pky == conv_h) {
                pky = 0;
                aoff += int(conv_cpitch4 - conv_h * conv_w4);
            }
        }
#elif defined(NHWC3_A)
        [[unroll]] for (int r = 0; r < TM; r++) aL[r] = aok[r] ? texelFetch(At, aaddr[r] + int(pic4)) : vec4(0.0);
        if (++pic4 == a_ic4) {
            pic4 = 0;
            if (++pkx == 3) {
                pkx = 0;
                ++pky;
            }
            NHWC3_TAP()
        }
#else
        [[unroll]] for (int r = 0; r < TM; r++) aL[r] = texelFetch(At, arow[r] + int(k4));
#endif
#ifdef CONV3
        const int ic = int(k4 / 3), ky = int(k4 % 3);
        vec4 shifted[3][TNV];
        [[unroll]] for (int j = 0; j < TNV; j++) {
            const int iy = cy[j] + ky - 1;
            const bool row_ok = iy >= 0 && iy < int(conv_h);
            const int t = int(b * strideB4) + ic * int(conv_cpitch4) + max(iy, 0) * int(conv_w4) + cx[j];
            const vec4 cur = row_ok ? texelFetch(Bt, t) : vec4(0.0);
            const vec4 prev = (row_ok && cx[j] > 0) ? texelFetch(Bt, t - 1) : vec4(0.0);
            const vec4 next = (row_ok && cx[j] + 1 < int(conv_w4)) ? texelFetch(Bt, t + 1) : vec4(0.0);
            shifted[0][j] = vec4(prev.w, cur.xyz);
            shifted[1][j] = cur;
            shifted[2][j] = vec4(cur.yzw, next.x);
        }
#define KU 3
#define BV(u, j) shifted[u][j]
#else
        vec4 bv[4][TNV];
        [[unroll]] for (int u = 0; u < 4; u++) {
            const int brow = int((k4 * 4 + u) * ldb4);
            [[unroll]] for (int j = 0; j < TNV; j++) bv[u][j] = texelFetch(Bt, brow + bcol[j]);
        }
#define KU 4
#define BV(u, j) bv[u][j]
#endif
        // Each accumulator takes its KU products in a row: llvmpipe lowers fma to a multiply and an add, and with
        // the products of a whole k step in flight LLVM spilled every one of them (1.4-1.5x slower).
        [[unroll]] for (int i = 0; i < TM; i++) [[unroll]] for (int j = 0; j < TNV; j++) {
            vec4 s = acc[i][j];
            [[unroll]] for (int u = 0; u < KU; u++) s = fma(vec4(aL[i][u]), BV(u, j), s);
            acc[i][j] = s;
        }
    }
    [[unroll]] for (int i = 0; i < TM; i++) {
        const uint m = m0 + i;
        if (m < M) {
            [[unroll]] for (int j = 0; j < TNV; j++) {
                const uint c4 = n0 / 4 + j * 8 + lane;
                if (c4 < N4) sio_store(b, m, c4, acc[i][j], N);
            }
        }
    }
}
