#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : enable
// Unfolds the k x k receptive fields of a conv into a matrix, so that the conv becomes one GEMM:
//   K-major (OUT_PMAJOR = 0): B[tile][ic*k*k + ky*k + kx][oy*OW + ox], pitch ld (the B of "weights x B");
//   P-major (OUT_PMAJOR = 1): B[tile*P + oy*OW + ox][ic*k*k + ky*k + kx], pitch ld (the A of "B x weights^T").
// The input is NCHW (x[base + tile*tile_stride + c*cpitch + y*W + x]) or NHWC (x[base + tile*tile_stride +
// (y*W + x)*cpitch + c]); base and the pitches let it read one part of a concatenated buffer. Out-of-image taps
// and the padding rows/columns K..pad4(K), P..ld are written as zeros (the padding contract).
// Integer division is scalarized on CPU devices (no SIMD divide), so the dispatch grid carries the pixel
// coordinates and the only divisions left are by the specialization constant KS, which compile to multiplies.
layout(local_size_x_id = 0) in;
layout(constant_id = 3) const uint IN_NHWC = 0;
layout(constant_id = 4) const uint OUT_PMAJOR = 0;
layout(constant_id = 5) const uint KS = 3;
layout(constant_id = 6) const uint OW4 = 1;   // ceil(OW / 4)
layout(constant_id = 7) const uint OHW4 = 1;  // OH * OW4

layout(std430, binding = 0) readonly buffer X_ { float X[]; };
layout(std430, binding = 1) writeonly buffer B_ { float B[]; };
layout(push_constant) uniform PC {
    uint IC, H, W, OH, OW;
    uint stride, pad;
    uint in_base, in_tile_stride, in_cpitch;
    uint ld;        // output pitch in floats
    uint rows;      // output rows per tile (K-major: pad4(K); P-major: OH*OW)
    uint out_tile_stride;  // K-major only, floats
};

float tap(uint base, uint ic, uint ky, uint kx, uint oy, uint ox) {
    const int iy = int(oy * stride + ky) - int(pad);
    const int ix = int(ox * stride + kx) - int(pad);
    if (iy < 0 || ix < 0 || iy >= int(H) || ix >= int(W)) return 0.0;
    const uint pix = uint(iy) * W + uint(ix);
    return IN_NHWC != 0 ? X[base + pix * in_cpitch + ic] : X[base + ic * in_cpitch + pix];
}

void main() {
    const uint KK = KS * KS, K = IC * KK;
    if (OUT_PMAJOR == 0) {
        // x: (k, oy, 4 pixels of the row) flattened, so that small maps still fill whole workgroups; the
        // divisions are by specialization constants. z: tile.
        const uint g = gl_GlobalInvocationID.x, tile = gl_GlobalInvocationID.z;
        const uint k = g / OHW4, p4 = g % OHW4, oy = p4 / OW4, ox0 = (p4 % OW4) * 4;
        if (k >= rows) return;
        const uint base = in_base + tile * in_tile_stride;
        const uint ic = k / KK, r = k % KK, ky = r / KS, kx = r % KS;
        const uint o = tile * out_tile_stride + k * ld + oy * OW + ox0;
        [[unroll]] for (uint e = 0; e < 4; e++) {
            if (ox0 + e < OW) B[o + e] = k < K ? tap(base, ic, ky, kx, oy, ox0 + e) : 0.0;
        }
        // The padding columns P..ld of each row, written by the last pixel group of the last output row.
        if (oy + 1 == OH && ox0 + 4 >= OW)
            for (uint c = OH * OW; c < ld; c++) B[tile * out_tile_stride + k * ld + c] = 0.0;
    } else {
        // x: 4 consecutive taps, y: output column ox, z: tile * OH + oy.
        const uint k0 = gl_GlobalInvocationID.x * 4, ox = gl_GlobalInvocationID.y;
        const uint tile = gl_GlobalInvocationID.z / OH, oy = gl_GlobalInvocationID.z % OH;
        if (k0 >= ld || ox >= OW) return;
        const uint base = in_base + tile * in_tile_stride;
        const uint o = (tile * rows + oy * OW + ox) * ld + k0;
        [[unroll]] for (uint e = 0; e < 4; e++) {
            const uint k = k0 + e;
            const uint ic = k / KK, r = k % KK;
            B[o + e] = k < K ? tap(base, ic, r / KS, r % KS, oy, ox) : 0.0;
        }
    }
}
