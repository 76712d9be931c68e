#version 450
#extension GL_EXT_control_flow_attributes : enable
// Fused multi-head self-attention, softmax(Q K^T / sqrt(dh)) V, with an online softmax: keys are visited in
// blocks of 4, the running max and sum are rescaled once per block, and the T x T score matrix never exists
// (memory O(T * d); the paper preset's 4099 tokens would need 64 MiB per head otherwise).
// qkv: [tiles * T, ld] rows holding q | k | v (each d wide, head h at columns h*DH); out: [tiles * T, ldo].
// One invocation per query row and head; the 8 lanes of a subgroup are 8 consecutive queries of one head, so
// every K/V fetch is the same texel for the whole subgroup.
layout(local_size_x_id = 0) in;
#ifdef DH4
layout(constant_id = 3) const uint DH4_SPEC = 0;  // unused: the head width is compiled in (see shaders.cmake)
#else
layout(constant_id = 3) const uint DH4 = 8;  // head width / 4
#endif
layout(binding = 0) uniform samplerBuffer QKVt;
layout(std430, binding = 1) writeonly buffer O_ { vec4 O4[]; };
layout(push_constant) uniform PC { uint T, d4, ld4, ldo4; float scale; };

void main() {
    const uint i = gl_GlobalInvocationID.x, h = gl_GlobalInvocationID.y, tile = gl_GlobalInvocationID.z;
    if (i >= T) return;
    const int row0 = int(tile * T);
    const int qoff = int(h * DH4), koff = int(d4 + h * DH4), voff = int(2 * d4 + h * DH4);
    vec4 q[DH4], acc[DH4];
    [[unroll]] for (uint c = 0; c < DH4; c++) {
        q[c] = texelFetch(QKVt, (row0 + int(i)) * int(ld4) + qoff + int(c)) * scale;
        acc[c] = vec4(0.0);
    }
    float m = -3.402823e38, l = 0.0;
    uint j = 0;
    for (; j + 4 <= T; j += 4) {
        vec4 s = vec4(0.0);
        [[unroll]] for (uint e = 0; e < 4; e++) {
            const int kb = (row0 + int(j + e)) * int(ld4) + koff;
            vec4 t = vec4(0.0);
            [[unroll]] for (uint c = 0; c < DH4; c++) t = fma(q[c], texelFetch(QKVt, kb + int(c)), t);
            s[e] = t.x + t.y + t.z + t.w;
        }
        const float mn = max(m, max(max(s.x, s.y), max(s.z, s.w)));
        const float corr = exp(m - mn);
        const vec4 p = exp(s - mn);
        l = l * corr + (p.x + p.y + p.z + p.w);
        [[unroll]] for (uint c = 0; c < DH4; c++) acc[c] *= corr;
        [[unroll]] for (uint e = 0; e < 4; e++) {
            const int vb = (row0 + int(j + e)) * int(ld4) + voff;
            [[unroll]] for (uint c = 0; c < DH4; c++) acc[c] = fma(vec4(p[e]), texelFetch(QKVt, vb + int(c)), acc[c]);
        }
        m = mn;
    }
    for (; j < T; j++) {
        const int kb = (row0 + int(j)) * int(ld4) + koff;
        vec4 t = vec4(0.0);
        [[unroll]] for (uint c = 0; c < DH4; c++) t = fma(q[c], texelFetch(QKVt, kb + int(c)), t);
        const float s = t.x + t.y + t.z + t.w;
        const float mn = max(m, s);
        const float corr = exp(m - mn), p = exp(s - mn);
        l = l * corr + p;
        const int vb = (row0 + int(j)) * int(ld4) + voff;
        [[unroll]] for (uint c = 0; c < DH4; c++) acc[c] = fma(vec4(p), texelFetch(QKVt, vb + int(c)), acc[c] * corr);
        m = mn;
    }
    const float inv = 1.0 / l;
    [[unroll]] for (uint c = 0; c < DH4; c++) O4[(row0 + int(i)) * int(ldo4) + qoff + int(c)] = acc[c] * inv;
}
