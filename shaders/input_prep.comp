#version 450
// uint8 RGB tiles (HWC, packed 4 bytes a word) -> normalized fp32 NCHW: (v / 255 - mean[c]) / std[c].
// One invocation per 4 pixels: 3 word loads and one vec4 store per plane when HW % 4 == 0 (the 4 pixels'
// 12 bytes are 3 whole words); byte by byte otherwise. The per-byte form ran 4-5 ms for 8 tiles on lavapipe.
layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer In_ { uint bytes[]; };
layout(std430, binding = 1) writeonly buffer X_ { float X[]; };
layout(std430, binding = 1) writeonly buffer X4_ { vec4 X4[]; };
layout(push_constant) uniform PC {
    uint HW, tiles;
    float mean0, mean1, mean2;
    float inv_std0, inv_std1, inv_std2;
};

float byte_at(uint i) { return float((bytes[i >> 2] >> ((i & 3u) * 8u)) & 0xffu); }
vec4 unpack(uint w) { return vec4(w & 0xffu, (w >> 8) & 0xffu, (w >> 16) & 0xffu, w >> 24); }

void main() {
    const uint q = gl_GlobalInvocationID.x, tile = gl_GlobalInvocationID.y;
    if (4 * q >= HW || tile >= tiles) return;
    const vec3 mean = vec3(mean0, mean1, mean2), inv = vec3(inv_std0, inv_std1, inv_std2) / 255.0;
    if ((HW & 3u) == 0) {
        const uint w = (tile * HW + 4 * q) * 3u / 4u;  // the 4 pixels' bytes: r0 g0 b0 r1 | g1 b1 r2 g2 | b2 r3 g3 b3
        const vec4 a = unpack(bytes[w]), b = unpack(bytes[w + 1]), c = unpack(bytes[w + 2]);
        const uint dst4 = (tile * 3u * HW + 4 * q) / 4u, plane4 = HW / 4u;
        X4[dst4] = (vec4(a.x, a.w, b.z, c.y) * inv.x) - mean.x * inv.x * 255.0;
        X4[dst4 + plane4] = (vec4(a.y, b.x, b.w, c.z) * inv.y) - mean.y * inv.y * 255.0;
        X4[dst4 + 2 * plane4] = (vec4(a.z, b.y, c.x, c.w) * inv.z) - mean.z * inv.z * 255.0;
        return;
    }
    for (uint p = 4 * q; p < min(4 * q + 4, HW); p++) {
        const uint src = (tile * HW + p) * 3u;
        const uint dst = tile * 3u * HW + p;
        X[dst] = (byte_at(src) / 255.0 - mean0) * inv_std0;
        X[dst + HW] = (byte_at(src + 1) / 255.0 - mean1) * inv_std1;
        X[dst + 2 * HW] = (byte_at(src + 2) / 255.0 - mean2) * inv_std2;
    }
}
