#version 450
// The road-shape tokens: token (patch_tokens + k) of tile t = (c[t][k] * scale[k]) * w[k] + b[k], k < 3.
layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer C_ { float coeff[]; };
layout(std430, binding = 1) readonly buffer W_ { vec4 W4[]; };
layout(std430, binding = 2) readonly buffer Bias_ { vec4 B4[]; };
layout(std430, binding = 3) writeonly buffer H_ { vec4 H4[]; };
layout(push_constant) uniform PC {
    uint d4, first_token, tokens, R;
    float scale0, scale1, scale2;
};

void main() {
    const uint i = gl_GlobalInvocationID.x, k = gl_GlobalInvocationID.y, tile = gl_GlobalInvocationID.z;
    if (i >= d4 || k >= R) return;
    const float s = k == 0 ? scale0 : (k == 1 ? scale1 : scale2);
    const float c = coeff[tile * R + k] * s;
    H4[(tile * tokens + first_token + k) * d4 + i] = c * W4[k * d4 + i] + B4[k * d4 + i];
}
