#version 450
// y = (x - mean) / sqrt(var + eps) * gamma + beta over each row of d (d % 4 == 0), two passes in fp32 (the mean
// first, then the centred variance: no cancellation). One invocation per row: on lavapipe a row is a short
// vec4 loop, and rows are many (tiles x tokens).
layout(local_size_x_id = 0) in;
layout(binding = 0) uniform samplerBuffer Xt;
layout(binding = 1) uniform samplerBuffer Gt;
layout(binding = 2) uniform samplerBuffer Bt;
layout(std430, binding = 3) writeonly buffer Y_ { vec4 Y4[]; };
layout(push_constant) uniform PC { uint rows, d4, ldx4, ldy4; float eps; };

void main() {
    const uint r = gl_GlobalInvocationID.x;
    if (r >= rows) return;
    const int base = int(r * ldx4);
    vec4 s = vec4(0.0);
    for (uint i = 0; i < d4; i++) s += texelFetch(Xt, base + int(i));
    const float mean = (s.x + s.y + s.z + s.w) / float(d4 * 4);
    vec4 q = vec4(0.0);
    for (uint i = 0; i < d4; i++) {
        const vec4 c = texelFetch(Xt, base + int(i)) - mean;
        q = fma(c, c, q);
    }
    const float inv = inversesqrt((q.x + q.y + q.z + q.w) / float(d4 * 4) + eps);
    for (uint i = 0; i < d4; i++)
        Y4[r * ldy4 + i] = (texelFetch(Xt, base + int(i)) - mean) * inv * texelFetch(Gt, int(i)) + texelFetch(Bt, int(i));
}
