// The store stage shared by every GEMM variant: bias (per column or per row), activation, residual, and the
// output mapping. The including shader defines LOAD_BIAS4(i), LOAD_BIAS1(i), LOAD_RES4(i), STORE4(i, v) and
// STORE1(i, x), and declares the push constants below.
//
// Output mappings (one #define per shader variant):
//   default       C4[c_base4 + b * strideC4 + m * ldc4 + c4] = v (+ R at the same place in R's layout)
//   PS_NCHW       rows are the 4C channels of a conv before PixelShuffle(2), columns the pixels of an H x ps_w
//                 input (ps_w % 4 == 0); writes out[c][2y+i][2x+j] with channel pitch ldc4 * 4 floats
//   PS_NHWC       rows are pixels (of all tiles: row = tile * ps_p + y * ps_w + x), columns the 4C channels;
//                 writes NHWC out[tile][(2y+i) * 2 ps_w + 2x + j][c] with pixel pitch ldc4 * 4 floats
//   PS_ROWS_NCHW  rows are pixels as for PS_NHWC, columns the 4C channels; writes NCHW out[tile][c][2y+i][2x+j]
//                 with channel pitch ldc4 * 4 and tile stride strideC4 * 4 floats (one batch entry: b = 0)
//   ROWS_NCHW     rows are pixels (row = tile * ps_p + p), columns the channels; writes NCHW out[tile][c][p] with
//                 channel pitch ldc4 * 4 and tile stride strideC4 * 4 floats (one batch entry): the pixel-row form
//                 of a small map's conv whose consumer wants NCHW (the 4 x 4 bottleneck)
#include "common/activation.glsl"

void sio_store(uint b, uint m, uint c4, vec4 acc, uint N) {
    vec4 v = acc;
    if (HAS_BIAS != 0) v += BIAS_PER_ROW != 0 ? vec4(LOAD_BIAS1(m)) : LOAD_BIAS4(c4);
    v = sio_activate(v, ACT);
#if defined(PS_NCHW)
    const uint p = c4 * 4, y = p / ps_w, x = p % ps_w;
    const uint c = m >> 2, i = (m >> 1) & 1u, j = m & 1u;
    const uint base = c_base4 * 4 + b * strideC4 * 4 + c * ldc4 * 4 + (2 * y + i) * (2 * ps_w) + 2 * x + j;
    [[unroll]] for (uint e = 0; e < 4; e++) if (p + e < N) STORE1(base + 2 * e, v[e]);
#elif defined(PS_NHWC)
    const uint tile = m / ps_p, p = m % ps_p, y = p / ps_w, x = p % ps_w;
    const uint pix0 = tile * 4 * ps_p + (2 * y) * (2 * ps_w) + 2 * x;
    const uint pitch = ldc4 * 4;
    // The 4 columns are the sub-pixels (i, j) = (0,0), (0,1), (1,0), (1,1) of output channel c4.
    STORE1(c_base4 * 4 + pix0 * pitch + c4, v.x);
    STORE1(c_base4 * 4 + (pix0 + 1) * pitch + c4, v.y);
    STORE1(c_base4 * 4 + (pix0 + 2 * ps_w) * pitch + c4, v.z);
    STORE1(c_base4 * 4 + (pix0 + 2 * ps_w + 1) * pitch + c4, v.w);
#elif defined(PS_ROWS_NCHW)
    const uint tile = m / ps_p, p = m % ps_p, y = p / ps_w, x = p % ps_w;
    const uint base = c_base4 * 4 + tile * strideC4 * 4 + c4 * ldc4 * 4 + (2 * y) * (2 * ps_w) + 2 * x;
    STORE1(base, v.x);
    STORE1(base + 1, v.y);
    STORE1(base + 2 * ps_w, v.z);
    STORE1(base + 2 * ps_w + 1, v.w);
#elif defined(ROWS_NCHW)
    const uint tile = m / ps_p, p = m % ps_p;
    const uint base = c_base4 * 4 + tile * strideC4 * 4 + c4 * 4 * (ldc4 * 4) + p;
    [[unroll]] for (uint e = 0; e < 4; e++) if (c4 * 4 + e < N) STORE1(base + e * (ldc4 * 4), v[e]);
#else
    if (HAS_RES != 0) v += LOAD_RES4(r_base4 + b * strideR4 + m * ldr4 + c4);
    STORE4(c_base4 + b * strideC4 + m * ldc4 + c4, v);
#endif
}
