#version 450
// uint8 RGB tiles (HWC, packed 4 bytes a word) -> normalized fp32 NCHW: (v / 255 - mean[c]) / std[c].
layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer In_ { uint bytes[]; };
layout(std430, binding = 1) writeonly buffer X_ { float X[]; };
layout(push_constant) uniform PC {
    uint HW, tiles;
    float mean0, mean1, mean2;
    float inv_std0, inv_std1, inv_std2;
};

float byte_at(uint i) { return float((bytes[i >> 2] >> ((i & 3u) * 8u)) & 0xffu); }

void main() {
    const uint p = gl_GlobalInvocationID.x, tile = gl_GlobalInvocationID.y;
    if (p >= HW || tile >= tiles) return;
    const uint src = (tile * HW + p) * 3u;
    const uint dst = tile * 3u * HW + p;
    X[dst] = (byte_at(src) / 255.0 - mean0) * inv_std0;
    X[dst + HW] = (byte_at(src + 1) / 255.0 - mean1) * inv_std1;
    X[dst + 2 * HW] = (byte_at(src + 2) / 255.0 - mean2) * inv_std2;
}
