#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : enable
// Unfolds the k x k receptive fields of a conv into a matrix, so that the conv becomes one GEMM:
//   K-major (OUT_PMAJOR = 0): B[tile][ic*k*k + ky*k + kx][oy*OW + ox], pitch ld (the B of "weights x B");
//   P-major (OUT_PMAJOR = 1): B[tile*P + oy*OW + ox][ic*k*k + ky*k + kx], pitch ld (the A of "B x weights^T").
// The input is NCHW (x[base + tile*tile_stride + c*cpitch + y*W + x]) or NHWC (x[base + tile*tile_stride +
// (y*W + x)*cpitch + c]); base and the pitches let it read one part of a concatenated buffer. Out-of-image taps
// and the padding rows/columns K..pad4(K), P..ld are written as zeros (the padding contract).
layout(local_size_x_id = 0) in;
layout(constant_id = 3) const uint IN_NHWC = 0;
layout(constant_id = 4) const uint OUT_PMAJOR = 0;

layout(std430, binding = 0) readonly buffer X_ { float X[]; };
layout(std430, binding = 1) writeonly buffer B_ { vec4 B4[]; };
layout(push_constant) uniform PC {
    uint IC, H, W, OH, OW;
    uint KS, stride, pad;
    uint in_base, in_tile_stride, in_cpitch;
    uint ld4;              // output pitch in vec4
    uint rows;             // output rows per tile (K-major: pad4(K); P-major: OH*OW)
    uint out_tile_stride4; // K-major only
};

float tap(uint tile, uint k, uint p) {
    const uint KK = KS * KS, P = OH * OW;
    if (k >= IC * KK || p >= P) return 0.0;
    const uint ic = k / KK, r = k % KK, ky = r / KS, kx = r % KS;
    const int iy = int((p / OW) * stride + ky) - int(pad);
    const int ix = int((p % OW) * stride + kx) - int(pad);
    if (iy < 0 || ix < 0 || iy >= int(H) || ix >= int(W)) return 0.0;
    const uint pix = uint(iy) * W + uint(ix);
    const uint base = in_base + tile * in_tile_stride;
    return IN_NHWC != 0 ? X[base + pix * in_cpitch + ic] : X[base + ic * in_cpitch + pix];
}

void main() {
    const uint c4 = gl_GlobalInvocationID.x, row = gl_GlobalInvocationID.y, tile = gl_GlobalInvocationID.z;
    if (c4 >= ld4 || row >= rows) return;
    vec4 v;
    if (OUT_PMAJOR == 0) {
        [[unroll]] for (uint e = 0; e < 4; e++) v[e] = tap(tile, row, c4 * 4 + e);
        B4[tile * out_tile_stride4 + row * ld4 + c4] = v;
    } else {
        [[unroll]] for (uint e = 0; e < 4; e++) v[e] = tap(tile, c4 * 4 + e, row);
        B4[(tile * rows + row) * ld4 + c4] = v;
    }
}
