#include "engine/reference/attention.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "engine/reference/dot.h"
#include "engine/reference/gemm.h"
#include "engine/reference/parallel.h"

namespace engine::reference {
namespace {

// Columns [first, first + count) of the last dimension of a rank-3 tensor.
Tensor columns(const Tensor& x, int64_t first, int64_t count) {
    const int64_t rows = x.dim(0) * x.dim(1), c = x.dim(2);
    Tensor y({x.dim(0), x.dim(1), count});
    for (int64_t r = 0; r < rows; ++r) {
        std::copy(x.ptr() + r * c + first, x.ptr() + r * c + first + count, y.ptr() + r * count);
    }
    return y;
}

// [N, T, D] -> [N, heads, T, D / heads].
Tensor by_head(const Tensor& x, int64_t heads) {
    const int64_t n = x.dim(0), t = x.dim(1), d = x.dim(2), dh = d / heads;
    Tensor y({n, heads, t, dh});
    for (int64_t b = 0; b < n; ++b)
        for (int64_t j = 0; j < t; ++j)
            for (int64_t h = 0; h < heads; ++h) {
                const float* src = x.ptr() + (b * t + j) * d + h * dh;
                std::copy(src, src + dh, y.ptr() + ((b * heads + h) * t + j) * dh);
            }
    return y;
}

}  // namespace

Tensor scaled_dot_product_attention(const Tensor& q, const Tensor& k, const Tensor& v, int64_t heads) {
    expect_rank(q, 3, "attention q");
    if (k.shape != q.shape || v.shape != q.shape || heads < 1 || q.dim(2) % heads != 0) {
        throw Error("attention: q " + to_string(q.shape) + ", k " + to_string(k.shape) + ", v " + to_string(v.shape) +
                    ", " + std::to_string(heads) + " heads");
    }
    const int64_t n = q.dim(0), t = q.dim(1), d = q.dim(2), dh = d / heads;
    const double scale = 1.0 / std::sqrt(static_cast<double>(dh));
    Tensor out(q.shape);
    // Keys and values regrouped per (sample, head) as contiguous [T, dh] blocks, so that the sweep over all
    // keys of one query streams memory instead of striding across the other heads' columns.
    const Tensor kh = by_head(k, heads), vh = by_head(v, heads);
    // One (sample, head, query row) per work item.
    parallel_for(n * heads * t, [&](int64_t w0, int64_t w1) {
        std::vector<double> p(static_cast<size_t>(t));
        std::vector<double> acc(static_cast<size_t>(dh));
        for (int64_t item = w0; item < w1; ++item) {
            const int64_t b = item / (heads * t), h = item / t % heads, i = item % t;
            const int64_t base = b * t * d, col = h * dh, head_base = (b * heads + h) * t * dh;
            const float* qi = q.ptr() + base + i * d + col;
            double m = -INFINITY;
            for (int64_t j = 0; j < t; ++j) {
                const float* kj = kh.ptr() + head_base + j * dh;
                p[j] = dot_double(qi, kj, dh) * scale;
                m = std::max(m, p[j]);
            }
            double sum = 0.0;
            for (int64_t j = 0; j < t; ++j) sum += (p[j] = std::exp(p[j] - m));
            std::fill(acc.begin(), acc.end(), 0.0);
            for (int64_t j = 0; j < t; ++j) {
                const float* vj = vh.ptr() + head_base + j * dh;
                for (int64_t c = 0; c < dh; ++c) acc[c] += p[j] * vj[c];
            }
            float* oi = out.ptr() + base + i * d + col;
            for (int64_t c = 0; c < dh; ++c) oi[c] = static_cast<float>(acc[c] / sum);
        }
    });
    return out;
}

Tensor multi_head_self_attention(const Tensor& x, const Tensor& in_proj_w, const Tensor* in_proj_b, const Tensor& out_w,
                                 const Tensor* out_b, int64_t heads) {
    expect_rank(x, 3, "self-attention input");
    const int64_t d = x.dim(2);
    if (in_proj_w.shape != Shape{3 * d, d} || out_w.shape != Shape{d, d}) {
        throw Error("self-attention: input " + to_string(x.shape) + ", in_proj " + to_string(in_proj_w.shape) +
                    ", out_proj " + to_string(out_w.shape));
    }
    const Tensor qkv = linear(x, in_proj_w, in_proj_b);
    const Tensor att =
        scaled_dot_product_attention(columns(qkv, 0, d), columns(qkv, d, d), columns(qkv, 2 * d, d), heads);
    return linear(att, out_w, out_b);
}

Tensor stack_qkv(const Tensor& q, const Tensor& k, const Tensor& v) {
    if (q.rank() < 1 || k.shape != q.shape || v.shape != q.shape) {
        throw Error("stack_qkv: q " + to_string(q.shape) + ", k " + to_string(k.shape) + ", v " + to_string(v.shape));
    }
    Shape shape = q.shape;
    shape[0] *= 3;
    Tensor y(shape);
    std::copy(q.data.begin(), q.data.end(), y.data.begin());
    std::copy(k.data.begin(), k.data.end(), y.data.begin() + q.numel());
    std::copy(v.data.begin(), v.data.end(), y.data.begin() + 2 * q.numel());
    return y;
}

}  // namespace engine::reference
