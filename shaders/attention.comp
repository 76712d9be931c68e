#version 450
#extension GL_EXT_control_flow_attributes : enable
// Fused multi-head self-attention, softmax(Q K^T / sqrt(dh)) V, with an online softmax: keys are visited in
// blocks of 4, the running max and sum are rescaled once per block, and the T x T score matrix never exists
// (memory O(T * d); the paper preset's 4099 tokens would need 64 MiB per head otherwise).
// qkv: [tiles * T, ld] rows holding q | k | v (each d wide, head h at columns h*DH); out: [tiles * T, ldo].
// One invocation per QPL query rows and a head: in each group of 8 invocations (a subgroup on lavapipe) lane l
// takes queries base + 8 r + l, r < QPL, so every K/V fetch is the same texel for the whole subgroup and is used
// by QPL queries (fetches, not FMAs, bound this kernel on llvmpipe: half the samples sit in the texel-fetch
// function). CPU devices use 12, GPUs 1: the fastest of 4..16 on both presets (docs/design/engine-network.md).
layout(local_size_x_id = 0) in;
#ifdef DH4
layout(constant_id = 3) const uint DH4_SPEC = 0;  // unused: the head width is compiled in (see shaders.cmake)
#else
layout(constant_id = 3) const uint DH4 = 8;  // head width / 4
#endif
layout(constant_id = 4) const int QPL = 1;  // query rows per invocation
layout(binding = 0) uniform samplerBuffer QKVt;
layout(std430, binding = 1) writeonly buffer O_ { vec4 O4[]; };
layout(push_constant) uniform PC { uint T, d4, ld4, ldo4; float scale; };

void main() {
    const uint gx = gl_GlobalInvocationID.x, h = gl_GlobalInvocationID.y, tile = gl_GlobalInvocationID.z;
    const uint i0 = (gx / 8) * 8 * uint(QPL) + gx % 8;
    if (i0 >= T) return;  // the first query of an invocation decides; later ones past T are computed, not stored
    const int row0 = int(tile * T);
    const int qoff = int(h * DH4), koff = int(d4 + h * DH4), voff = int(2 * d4 + h * DH4);
    vec4 q[QPL][DH4], acc[QPL][DH4];
    float m[QPL], l[QPL];
    [[unroll]] for (int r = 0; r < QPL; r++) {
        const int qi = int(min(i0 + uint(r) * 8, T - 1));
        [[unroll]] for (uint c = 0; c < DH4; c++) {
            q[r][c] = texelFetch(QKVt, (row0 + qi) * int(ld4) + qoff + int(c)) * scale;
            acc[r][c] = vec4(0.0);
        }
        m[r] = -3.402823e38;
        l[r] = 0.0;
    }
    uint j = 0;
    for (; j + 4 <= T; j += 4) {
        vec4 s[QPL];
        [[unroll]] for (int r = 0; r < QPL; r++) s[r] = vec4(0.0);
        [[unroll]] for (uint e = 0; e < 4; e++) {
            const int kb = (row0 + int(j + e)) * int(ld4) + koff;
            vec4 t[QPL];
            [[unroll]] for (int r = 0; r < QPL; r++) t[r] = vec4(0.0);
            [[unroll]] for (uint c = 0; c < DH4; c++) {
                const vec4 k = texelFetch(QKVt, kb + int(c));
                [[unroll]] for (int r = 0; r < QPL; r++) t[r] = fma(q[r][c], k, t[r]);
            }
            [[unroll]] for (int r = 0; r < QPL; r++) s[r][e] = t[r].x + t[r].y + t[r].z + t[r].w;
        }
        vec4 p[QPL];
        float corrs[QPL];
        [[unroll]] for (int r = 0; r < QPL; r++) {
            const float mn = max(m[r], max(max(s[r].x, s[r].y), max(s[r].z, s[r].w)));
            const float corr = exp(m[r] - mn);
            p[r] = exp(s[r] - mn);
            l[r] = l[r] * corr + (p[r].x + p[r].y + p[r].z + p[r].w);
            corrs[r] = corr;
            m[r] = mn;
        }
        // Each accumulator takes the block's rescale and 4 products in a row (llvmpipe's fma is a multiply and
        // an add; independent products got hoisted and spilled).
        const int vb = (row0 + int(j)) * int(ld4) + voff;
        [[unroll]] for (uint c = 0; c < DH4; c++) {
            vec4 v[4];
            [[unroll]] for (uint e = 0; e < 4; e++) v[e] = texelFetch(QKVt, vb + int(e) * int(ld4) + int(c));
            [[unroll]] for (int r = 0; r < QPL; r++) {
                vec4 a = acc[r][c] * corrs[r];
                [[unroll]] for (uint e = 0; e < 4; e++) a = fma(vec4(p[r][e]), v[e], a);
                acc[r][c] = a;
            }
        }
    }
    for (; j < T; j++) {
        const int kb = (row0 + int(j)) * int(ld4) + koff, vb = (row0 + int(j)) * int(ld4) + voff;
        vec4 t[QPL];
        [[unroll]] for (int r = 0; r < QPL; r++) t[r] = vec4(0.0);
        [[unroll]] for (uint c = 0; c < DH4; c++) {
            const vec4 k = texelFetch(QKVt, kb + int(c));
            [[unroll]] for (int r = 0; r < QPL; r++) t[r] = fma(q[r][c], k, t[r]);
        }
        float p[QPL], corr[QPL];
        [[unroll]] for (int r = 0; r < QPL; r++) {
            const float sc = t[r].x + t[r].y + t[r].z + t[r].w;
            const float mn = max(m[r], sc);
            corr[r] = exp(m[r] - mn);
            p[r] = exp(sc - mn);
            l[r] = l[r] * corr[r] + p[r];
            m[r] = mn;
        }
        [[unroll]] for (uint c = 0; c < DH4; c++) {
            const vec4 v = texelFetch(QKVt, vb + int(c));
            [[unroll]] for (int r = 0; r < QPL; r++) acc[r][c] = fma(vec4(p[r]), v, acc[r][c] * corr[r]);
        }
    }
    [[unroll]] for (int r = 0; r < QPL; r++) {
        const uint qi = i0 + uint(r) * 8;
        if (qi < T) {
            const float inv = 1.0 / l[r];
            [[unroll]] for (uint c = 0; c < DH4; c++) O4[(row0 + int(qi)) * int(ldo4) + qoff + int(c)] = acc[r][c] * inv;
        }
    }
}
