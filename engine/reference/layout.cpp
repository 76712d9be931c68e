#include "engine/reference/layout.h"

#include <algorithm>
#include <string>

namespace engine::reference {

Tensor image_to_tokens(const Tensor& x) {
    expect_rank(x, 4, "image_to_tokens input");
    const int64_t n = x.dim(0), c = x.dim(1), hw = x.dim(2) * x.dim(3);
    Tensor y({n, hw, c});
    for (int64_t b = 0; b < n; ++b)
        for (int64_t ch = 0; ch < c; ++ch) {
            const float* src = x.ptr() + (b * c + ch) * hw;
            float* dst = y.ptr() + b * hw * c + ch;
            for (int64_t t = 0; t < hw; ++t) dst[t * c] = src[t];
        }
    return y;
}

Tensor tokens_to_image(const Tensor& x, int64_t h, int64_t w) {
    expect_rank(x, 3, "tokens_to_image input");
    const int64_t n = x.dim(0), t = x.dim(1), c = x.dim(2);
    if (t != h * w) {
        throw Error("tokens_to_image: " + to_string(x.shape) + " is not a " + std::to_string(h) + "x" +
                    std::to_string(w) + " grid");
    }
    Tensor y({n, c, h, w});
    for (int64_t b = 0; b < n; ++b)
        for (int64_t ch = 0; ch < c; ++ch) {
            const float* src = x.ptr() + b * t * c + ch;
            float* dst = y.ptr() + (b * c + ch) * t;
            for (int64_t k = 0; k < t; ++k) dst[k] = src[k * c];
        }
    return y;
}

Tensor slice_tokens(const Tensor& x, int64_t first, int64_t count) {
    expect_rank(x, 3, "slice_tokens input");
    const int64_t n = x.dim(0), t = x.dim(1), c = x.dim(2);
    if (first < 0 || count < 0 || first + count > t) {
        throw Error("slice_tokens: tokens [" + std::to_string(first) + ", " + std::to_string(first + count) + ") of " +
                    to_string(x.shape));
    }
    Tensor y({n, count, c});
    for (int64_t b = 0; b < n; ++b) {
        const float* src = x.ptr() + (b * t + first) * c;
        std::copy(src, src + count * c, y.ptr() + b * count * c);
    }
    return y;
}

Tensor concat_channels(const std::vector<const Tensor*>& parts) {
    if (parts.empty()) throw Error("concat_channels: no inputs");
    const Tensor& first = *parts.front();
    if (first.rank() < 2) throw Error("concat_channels: input " + to_string(first.shape) + " has rank < 2");
    int64_t total_c = 0;
    for (const Tensor* p : parts) {
        bool same = p->rank() == first.rank();
        for (int64_t d = 0; same && d < first.rank(); ++d) same = d == 1 || p->dim(d) == first.dim(d);
        if (!same) {
            throw Error("concat_channels: " + to_string(p->shape) + " does not match " + to_string(first.shape) +
                        " outside dimension 1");
        }
        total_c += p->dim(1);
    }
    const int64_t n = first.dim(0);
    int64_t inner = 1;
    for (int64_t d = 2; d < first.rank(); ++d) inner *= first.dim(d);
    Shape shape = first.shape;
    shape[1] = total_c;
    Tensor y(shape);
    for (int64_t b = 0; b < n; ++b) {
        float* dst = y.ptr() + b * total_c * inner;
        for (const Tensor* p : parts) {
            const int64_t block = p->dim(1) * inner;
            std::copy(p->ptr() + b * block, p->ptr() + (b + 1) * block, dst);
            dst += block;
        }
    }
    return y;
}

Tensor flatten(const Tensor& x) {
    if (x.rank() < 1) throw Error("flatten: input has rank 0");
    const int64_t n = x.dim(0);
    return reshape(x, {n, n == 0 ? 0 : x.numel() / n});
}

Tensor reshape(Tensor x, Shape shape) {
    if (numel_of(shape) != x.numel()) { throw Error("reshape: " + to_string(x.shape) + " to " + to_string(shape)); }
    x.shape = std::move(shape);
    return x;
}

}  // namespace engine::reference
