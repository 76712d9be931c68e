#version 450
#extension GL_GOOGLE_include_directive : require
// Elementwise ops over n4 vec4s: y = act(alpha * a (+|*) beta * b). Codes match engine::ops::EltwiseOp.
#include "common/activation.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 3) const uint OP = 0;   // 0: unary, 1: add, 2: mul
layout(constant_id = 4) const uint ACT = 0;

layout(std430, binding = 0) readonly buffer A_ { vec4 A4[]; };
layout(std430, binding = 1) readonly buffer B_ { vec4 B4[]; };
layout(std430, binding = 2) writeonly buffer Y_ { vec4 Y4[]; };
layout(push_constant) uniform PC { uint n4; float alpha; float beta; };

void main() {
    const uint i = gl_GlobalInvocationID.x;
    if (i >= n4) return;
    vec4 x = alpha * A4[i];
    if (OP == 1) x += beta * B4[i];
    if (OP == 2) x *= beta * B4[i];
    Y4[i] = sio_activate(x, ACT);
}
