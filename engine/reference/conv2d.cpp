#include "engine/reference/conv2d.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "engine/reference/parallel.h"

namespace engine::reference {
namespace {

void check_vec(const Tensor* t, int64_t n, const char* what) {
    if (t != nullptr && (t->rank() != 1 || t->dim(0) != n)) {
        throw Error(std::string(what) + ": shape " + to_string(t->shape) + ", expected [" + std::to_string(n) + "]");
    }
}

// Smallest o >= 0 with o * s + k - p >= 0, and largest o < out with o * s + k - p < in (exclusive end).
void valid_range(int64_t in, int64_t out, int64_t s, int64_t k, int64_t p, int64_t& begin, int64_t& end) {
    const int64_t lo = p - k;  // need o * s >= lo
    begin = lo <= 0 ? 0 : (lo + s - 1) / s;
    const int64_t hi = in - 1 + p - k;  // need o * s <= hi
    end = hi < 0 ? 0 : std::min(out, hi / s + 1);
    if (end < begin) end = begin;
}

}  // namespace

Tensor conv2d(const Tensor& x, const Tensor& w, const Tensor* bias, int64_t stride, int64_t pad,
              const ActivationSpec& act) {
    expect_rank(x, 4, "conv2d input");
    expect_rank(w, 4, "conv2d weight");
    const int64_t n = x.dim(0), c = x.dim(1), h = x.dim(2), wd = x.dim(3);
    const int64_t oc = w.dim(0), kh = w.dim(2), kw = w.dim(3);
    if (w.dim(1) != c || stride < 1 || pad < 0 || h + 2 * pad < kh || wd + 2 * pad < kw) {
        throw Error("conv2d: input " + to_string(x.shape) + ", weight " + to_string(w.shape) + ", stride " +
                    std::to_string(stride) + ", pad " + std::to_string(pad));
    }
    check_vec(bias, oc, "conv2d bias");
    const int64_t oh = (h + 2 * pad - kh) / stride + 1, ow = (wd + 2 * pad - kw) / stride + 1;
    Tensor y({n, oc, oh, ow});
    // One output plane at a time in double; each weight tap sweeps the plane with a contiguous inner loop.
    parallel_for(n * oc, [&](int64_t p0, int64_t p1) {
        std::vector<double> acc(static_cast<size_t>(oh * ow));
        for (int64_t plane_index = p0; plane_index < p1; ++plane_index) {
            const int64_t b = plane_index / oc, o = plane_index % oc;
            std::fill(acc.begin(), acc.end(), bias ? bias->data[o] : 0.0);
            for (int64_t i = 0; i < c; ++i) {
                const float* plane = x.ptr() + ((b * c + i) * h) * wd;
                for (int64_t ky = 0; ky < kh; ++ky) {
                    int64_t y0, y1;
                    valid_range(h, oh, stride, ky, pad, y0, y1);
                    for (int64_t kx = 0; kx < kw; ++kx) {
                        int64_t x0, x1;
                        valid_range(wd, ow, stride, kx, pad, x0, x1);
                        const double wv = w.data[((o * c + i) * kh + ky) * kw + kx];
                        for (int64_t yy = y0; yy < y1; ++yy) {
                            const float* row = plane + (yy * stride + ky - pad) * wd + (kx - pad);
                            double* a = acc.data() + yy * ow;
                            for (int64_t xx = x0; xx < x1; ++xx) a[xx] += wv * row[xx * stride];
                        }
                    }
                }
            }
            float* out = y.ptr() + plane_index * oh * ow;
            for (int64_t k = 0; k < oh * ow; ++k) out[k] = static_cast<float>(activate(acc[k], act));
        }
    });
    return y;
}

Tensor conv_transpose2d(const Tensor& x, const Tensor& w, const Tensor* bias, int64_t stride, int64_t pad) {
    expect_rank(x, 4, "conv_transpose2d input");
    expect_rank(w, 4, "conv_transpose2d weight");
    const int64_t n = x.dim(0), ic = x.dim(1), h = x.dim(2), wd = x.dim(3);
    const int64_t oc = w.dim(1), kh = w.dim(2), kw = w.dim(3);
    const int64_t oh = (h - 1) * stride - 2 * pad + kh, ow = (wd - 1) * stride - 2 * pad + kw;
    if (w.dim(0) != ic || stride < 1 || pad < 0 || oh < 1 || ow < 1) {
        throw Error("conv_transpose2d: input " + to_string(x.shape) + ", weight " + to_string(w.shape) + ", stride " +
                    std::to_string(stride) + ", pad " + std::to_string(pad));
    }
    check_vec(bias, oc, "conv_transpose2d bias");
    Tensor y({n, oc, oh, ow});
    // Scatter form: every input pixel adds its weighted kernel into the output plane.
    parallel_for(n * oc, [&](int64_t p0, int64_t p1) {
        std::vector<double> acc(static_cast<size_t>(oh * ow));
        for (int64_t plane_index = p0; plane_index < p1; ++plane_index) {
            const int64_t b = plane_index / oc, o = plane_index % oc;
            std::fill(acc.begin(), acc.end(), bias ? bias->data[o] : 0.0);
            for (int64_t i = 0; i < ic; ++i) {
                const float* plane = x.ptr() + ((b * ic + i) * h) * wd;
                for (int64_t ky = 0; ky < kh; ++ky) {
                    for (int64_t kx = 0; kx < kw; ++kx) {
                        const double wv = w.data[((i * oc + o) * kh + ky) * kw + kx];
                        for (int64_t yy = 0; yy < h; ++yy) {
                            const int64_t oy = yy * stride - pad + ky;
                            if (oy < 0 || oy >= oh) continue;
                            for (int64_t xx = 0; xx < wd; ++xx) {
                                const int64_t ox = xx * stride - pad + kx;
                                if (ox >= 0 && ox < ow) acc[oy * ow + ox] += wv * plane[yy * wd + xx];
                            }
                        }
                    }
                }
            }
            float* out = y.ptr() + plane_index * oh * ow;
            for (int64_t k = 0; k < oh * ow; ++k) out[k] = static_cast<float>(acc[k]);
        }
    });
    return y;
}

Tensor pixel_shuffle(const Tensor& x, int64_t r) {
    expect_rank(x, 4, "pixel_shuffle input");
    const int64_t n = x.dim(0), cr = x.dim(1), h = x.dim(2), w = x.dim(3);
    if (r < 1 || cr % (r * r) != 0) {
        throw Error("pixel_shuffle: input " + to_string(x.shape) + " with factor " + std::to_string(r));
    }
    const int64_t c = cr / (r * r);
    Tensor y({n, c, h * r, w * r});
    for (int64_t b = 0; b < n; ++b)
        for (int64_t ch = 0; ch < c; ++ch)
            for (int64_t i = 0; i < r; ++i)
                for (int64_t j = 0; j < r; ++j) {
                    const float* src = x.ptr() + ((b * cr + ch * r * r + i * r + j) * h) * w;
                    float* dst = y.ptr() + ((b * c + ch) * h * r) * w * r;
                    for (int64_t yy = 0; yy < h; ++yy)
                        for (int64_t xx = 0; xx < w; ++xx) dst[(yy * r + i) * w * r + xx * r + j] = src[yy * w + xx];
                }
    return y;
}

ConvWeights conv_transpose2x2_as_subpixel(const Tensor& w_t, const Tensor* b_t, int64_t kernel) {
    expect_rank(w_t, 4, "conv_transpose2x2_as_subpixel weight");
    if (w_t.dim(2) != 2 || w_t.dim(3) != 2 || kernel < 1 || kernel % 2 == 0) {
        throw Error("conv_transpose2x2_as_subpixel: weight " + to_string(w_t.shape) + ", kernel " +
                    std::to_string(kernel) + " (needs [IC, OC, 2, 2] and an odd kernel)");
    }
    const int64_t ic = w_t.dim(0), oc = w_t.dim(1), k = kernel, centre = kernel / 2;
    check_vec(b_t, oc, "conv_transpose2x2_as_subpixel bias");
    ConvWeights out{Tensor({4 * oc, ic, k, k}), Tensor({4 * oc})};
    // Sub-pixel (i, j) of output channel o is conv channel 4 o + 2 i + j (PixelShuffle order), and it sees
    // input pixel (y, x) through ConvTranspose tap (i, j) only.
    for (int64_t o = 0; o < oc; ++o)
        for (int64_t i = 0; i < 2; ++i)
            for (int64_t j = 0; j < 2; ++j) {
                const int64_t q = 4 * o + 2 * i + j;
                out.bias.data[q] = b_t ? b_t->data[o] : 0.0f;
                for (int64_t c = 0; c < ic; ++c) {
                    out.weight.data[((q * ic + c) * k + centre) * k + centre] =
                        w_t.data[((c * oc + o) * 2 + i) * 2 + j];
                }
            }
    return out;
}

ConvWeights fold_batch_norm(const Tensor& w, const Tensor* b, const Tensor& gamma, const Tensor& beta,
                            const Tensor& mean, const Tensor& var, double eps) {
    if (w.rank() < 1) throw Error("fold_batch_norm: weight has rank 0");
    const int64_t oc = w.dim(0);
    check_vec(b, oc, "fold_batch_norm conv bias");
    check_vec(&gamma, oc, "fold_batch_norm gamma");
    check_vec(&beta, oc, "fold_batch_norm beta");
    check_vec(&mean, oc, "fold_batch_norm running_mean");
    check_vec(&var, oc, "fold_batch_norm running_var");
    ConvWeights out{w, Tensor({oc})};
    const int64_t per = oc == 0 ? 0 : w.numel() / oc;
    for (int64_t o = 0; o < oc; ++o) {
        const double scale = gamma.data[o] / std::sqrt(static_cast<double>(var.data[o]) + eps);
        for (int64_t k = 0; k < per; ++k)
            out.weight.data[o * per + k] = static_cast<float>(w.data[o * per + k] * scale);
        const double bias = b ? b->data[o] : 0.0;
        out.bias.data[o] = static_cast<float>((bias - mean.data[o]) * scale + beta.data[o]);
    }
    return out;
}

}  // namespace engine::reference
