#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : enable
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_KHR_shader_subgroup_basic : enable
#extension GL_KHR_shader_subgroup_shuffle_relative : enable
// Direct 3x3 convolution, padding 1, stride 1 or 2, NCHW -> NCHW, for CPU devices (lavapipe), after
// ../shared/notes/lavapipe.md ("conv_lvp"): no im2col and no shared memory; a channel's 9 x OCB weights are
// fetched once per channel as vec4 texels at lane-uniform addresses (they were a 64 KiB uniform buffer, but
// llvmpipe 22.3 broadcasts a uniform-buffer load only when its offset is built from constants and push constants;
// an offset that depends on the channel loop or the workgroup id made every weight an 8-lane gather); input rows
// are read as vec4 texels and the x-1 / x+4 neighbours come from the adjacent lanes by subgroup shuffles, one
// edge texel per lane for the subgroup's ends.
//
// An invocation computes 4 adjacent output pixels (one vec4) of RY output rows for OCB output channels: a
// "task" is (row block, x4) flattened row-block-major, so a subgroup's lanes are consecutive x4 of one row block
// except where a row ends - and there the neighbour is padding (zero) anyway, so shuffles never cross a row.
// Workgroup y is the block of OCB channels within the dispatch's chunk; z is the tile.
//
// Weights: the host packs each chunk of `ocn` output channels as [ic][ky][kx][ocn] (ocn % 4 == 0) and binds
// the chunk's 64 KiB window as a texel buffer; the bias is a texel buffer over all output channels.
// PS: PixelShuffle(2) on the way out: channel oc = 4c + 2i + j of the conv is pixel (2y+i, 2x+j) of channel c;
// a lane's (i, j = 0) and (i, j = 1) vec4s interleave into two vec4 stores of row 2y+i.
layout(local_size_x_id = 0) in;
layout(constant_id = 3) const uint ACT = 0;
layout(constant_id = 4) const int STRIDE = 1;
layout(constant_id = 5) const int RY = 8;   // output rows per invocation
layout(constant_id = 6) const int OCB = 8;  // output channels per invocation (a multiple of 4)
const int NIN = STRIDE * RY + 3 - STRIDE;  // input rows an invocation reads: RY + 2, or 2 RY + 1 at stride 2

layout(binding = 0) uniform samplerBuffer Xt;  // bound at the input view's base
layout(binding = 1) uniform samplerBuffer Wt;  // the chunk's weights, fetched at lane-uniform addresses
layout(binding = 2) uniform samplerBuffer Biast;
layout(std430, binding = 3) writeonly buffer Y_ { u64vec2 Y8[]; };  // vec4s, stored as 64-bit pairs
layout(push_constant) uniform PC {
    uint IC, H, W4;             // input map: channels, height, width / 4
    uint x_cpitch4, x_tile4;    // input channel pitch and tile stride, in vec4
    uint OH, OW4, tasks;        // output rows, output width / 4, row blocks x OW4
    uint y_cpitch4, y_tile4, y_base4;  // output view in vec4 (PS: of the 2x map)
    uint oc0, ocn;              // the dispatch's first output channel and its chunk width
};
#include "common/activation.glsl"
#include "common/pack64.glsl"

void main() {
    const uint lane = gl_SubgroupInvocationID;
    const uint t = gl_GlobalInvocationID.x;
    const bool valid = t < tasks;
    const uint tc = min(t, tasks - 1);  // lanes past the end compute a copy of the last task and store nothing
    const uint yb = tc / OW4, x4 = tc % OW4;
    const int y0 = int(yb) * RY;
    const uint ob = gl_WorkGroupID.y * OCB;
    const int xb = int(gl_WorkGroupID.z * x_tile4);
    const bool has_left = x4 > 0, has_right = x4 + 1 < W4;

    vec4 acc[RY][OCB];
    [[unroll]] for (int r = 0; r < RY; r++) [[unroll]] for (int o = 0; o < OCB; o++) acc[r][o] = vec4(0.0);

    for (uint ic = 0; ic < IC; ic++) {
        const int cb = xb + int(ic * x_cpitch4);
        const uint wb4 = (ic * 9 * ocn + ob) / 4;  // vec4 index of w[ic][0][0][ob]
        const uint wstep4 = ocn / 4;                 // one (ky, kx) tap further
        vec4 wv[9][OCB / 4];
        [[unroll]] for (int t = 0; t < 9; t++)
            [[unroll]] for (int g = 0; g < OCB / 4; g++) wv[t][g] = texelFetch(Wt, int(wb4 + uint(t) * wstep4 + uint(g)));
        vec4 rl[NIN], rc[NIN], rr[NIN];  // stride 1: each input row's three shifted vec4s, for the chains below
        [[unroll]] for (int ri = 0; ri < NIN; ri++) {
            const int iy = STRIDE * y0 + ri - 1;
            const bool row_ok = iy >= 0 && iy < int(H);
            const int rb = cb + clamp(iy, 0, int(H) - 1) * int(W4);
            if (STRIDE == 1) {
                vec4 v = texelFetch(Xt, rb + int(x4));
                const int e = lane == 0 ? int(x4) - 1 : int(x4) + 1;
                vec4 ev = texelFetch(Xt, rb + clamp(e, 0, int(W4) - 1));
                v = row_ok ? v : vec4(0.0);
                ev = row_ok ? ev : vec4(0.0);
                float left = subgroupShuffleUp(v.w, 1), right = subgroupShuffleDown(v.x, 1);
                left = lane == 0 ? ev.w : left;
                right = lane == 7 ? ev.x : right;
                left = has_left ? left : 0.0;
                right = has_right ? right : 0.0;
                rl[ri] = vec4(left, v.xyz);
                rc[ri] = v;
                rr[ri] = vec4(v.yzw, right);
            } else {
                // Output pixels 4 x4 .. 4 x4 + 3 read input columns 8 x4 - 1 .. 8 x4 + 7: texels 2 x4 and
                // 2 x4 + 1, and the last float of texel 2 x4 - 1 (the previous lane's second texel).
                vec4 c0 = texelFetch(Xt, rb + 2 * int(x4)), c1 = texelFetch(Xt, rb + 2 * int(x4) + 1);
                vec4 ev = texelFetch(Xt, rb + max(2 * int(x4) - 1, 0));
                c0 = row_ok ? c0 : vec4(0.0);
                c1 = row_ok ? c1 : vec4(0.0);
                float left = subgroupShuffleUp(c1.w, 1);
                left = lane == 0 ? (row_ok ? ev.w : 0.0) : left;
                left = has_left ? left : 0.0;
                const vec4 vl = vec4(left, c0.y, c0.w, c1.y), vc = vec4(c0.x, c0.z, c1.x, c1.z),
                           vr = vec4(c0.y, c0.w, c1.y, c1.w);
                [[unroll]] for (int ky = 0; ky < 3; ky++) {
                    // Output row r reads input row 2 r + ky (relative to this invocation's first input row).
                    const int d = ri - ky;
                    const int r = d / 2;
                    if (d >= 0 && d % 2 == 0 && r < RY) {  // compile-time after unrolling
                        [[unroll]] for (int o = 0; o < OCB; o++) {
                            const float w0 = wv[ky * 3][o / 4][o % 4];
                            const float w1 = wv[ky * 3 + 1][o / 4][o % 4];
                            const float w2 = wv[ky * 3 + 2][o / 4][o % 4];
                            acc[r][o] = fma(vec4(w0), vl, fma(vec4(w1), vc, fma(vec4(w2), vr, acc[r][o])));
                        }
                    }
                }
            }
        }
        // Stride 1: each accumulator takes its 9 products in a row once the channel's rows are fetched (llvmpipe
        // lowers fma to a multiply and an add; one accumulator load and store per channel instead of three).
        // Stride 2 keeps the per-row order above: its 2 RY + 1 rows held at once spilled more than they saved.
        if (STRIDE == 1) [[unroll]] for (int r = 0; r < RY; r++) [[unroll]] for (int o = 0; o < OCB; o++) {
            vec4 sacc = acc[r][o];
            [[unroll]] for (int ky = 0; ky < 3; ky++) {
                const int ri = r + ky;
                sacc = fma(vec4(wv[ky * 3][o / 4][o % 4]), rl[ri], sacc);
                sacc = fma(vec4(wv[ky * 3 + 1][o / 4][o % 4]), rc[ri], sacc);
                sacc = fma(vec4(wv[ky * 3 + 2][o / 4][o % 4]), rr[ri], sacc);
            }
            acc[r][o] = sacc;
        }
    }
    if (!valid) return;
    const uint tile = gl_WorkGroupID.z;
    [[unroll]] for (int o = 0; o < OCB; o++) {
        const float bias = texelFetch(Biast, int((oc0 + ob) / 4 + o / 4))[o % 4];
        [[unroll]] for (int r = 0; r < RY; r++) acc[r][o] = sio_activate(acc[r][o] + vec4(bias), ACT);
    }
#ifdef PS
    [[unroll]] for (int g = 0; g < OCB / 4; g++) {
        const uint c = (oc0 + ob) / 4 + g;
        [[unroll]] for (int r = 0; r < RY; r++) {
            const uint y = uint(y0 + r);
            if (y < OH) {
                [[unroll]] for (int i = 0; i < 2; i++) {
                    const vec4 a = acc[r][4 * g + 2 * i], b = acc[r][4 * g + 2 * i + 1];
                    const uint base = y_base4 + tile * y_tile4 + c * y_cpitch4 + (2 * y + i) * (2 * OW4) + 2 * x4;
                    Y8[base] = sio_pack64(vec4(a.x, b.x, a.y, b.y));
                    Y8[base + 1] = sio_pack64(vec4(a.z, b.z, a.w, b.w));
                }
            }
        }
    }
#else
    [[unroll]] for (int o = 0; o < OCB; o++) {
        const uint oc = oc0 + ob + o;
        [[unroll]] for (int r = 0; r < RY; r++) {
            const uint y = uint(y0 + r);
            if (y < OH) Y8[y_base4 + tile * y_tile4 + oc * y_cpitch4 + y * OW4 + x4] = sio_pack64(acc[r][o]);
        }
    }
#endif
}
