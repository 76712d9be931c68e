#include "engine/reference/gemm.h"

#include <string>

#include "engine/reference/dot.h"
#include "engine/reference/parallel.h"

namespace engine::reference {
namespace {

void check_bias(const Tensor* bias, int64_t n, const char* what) {
    if (bias != nullptr && (bias->rank() != 1 || bias->dim(0) != n)) {
        throw Error(std::string(what) + ": bias shape " + to_string(bias->shape) + ", expected [" + std::to_string(n) +
                    "]");
    }
}

}  // namespace

Tensor gemm(const Tensor& a, const Tensor& b, const Tensor* bias, const ActivationSpec& act) {
    expect_rank(a, 2, "gemm A");
    expect_rank(b, 2, "gemm B");
    const int64_t m = a.dim(0), k = a.dim(1), n = b.dim(1);
    if (b.dim(0) != k) throw Error("gemm: A " + to_string(a.shape) + " times B " + to_string(b.shape));
    check_bias(bias, n, "gemm");
    Tensor c({m, n});
    // Row of C accumulated in double, walking B row by row so that the inner loop is contiguous.
    parallel_for(m, [&](int64_t i0, int64_t i1) {
        std::vector<double> acc(static_cast<size_t>(n));
        for (int64_t i = i0; i < i1; ++i) {
            for (int64_t j = 0; j < n; ++j) acc[j] = bias ? bias->data[j] : 0.0;
            const float* a_row = a.ptr() + i * k;
            for (int64_t p = 0; p < k; ++p) {
                const double aip = a_row[p];
                const float* b_row = b.ptr() + p * n;
                for (int64_t j = 0; j < n; ++j) acc[j] += aip * b_row[j];
            }
            float* c_row = c.ptr() + i * n;
            for (int64_t j = 0; j < n; ++j) c_row[j] = static_cast<float>(activate(acc[j], act));
        }
    });
    return c;
}

Tensor linear(const Tensor& x, const Tensor& w, const Tensor* b, const ActivationSpec& act) {
    expect_rank(w, 2, "linear weight");
    if (x.rank() < 1) throw Error("linear: input has rank 0");
    const int64_t in = w.dim(1), out = w.dim(0);
    if (x.dim(-1) != in) {
        throw Error("linear: input " + to_string(x.shape) + " with weight [out, in] = " + to_string(w.shape));
    }
    check_bias(b, out, "linear");
    Shape shape = x.shape;
    shape.back() = out;
    Tensor y(shape);
    int64_t rows = 1;
    for (int64_t d = 0; d + 1 < x.rank(); ++d) rows *= x.dim(d);
    // Both x rows and W rows are contiguous in the torch layout: each output is one dot product.
    parallel_for(rows, [&](int64_t r0, int64_t r1) {
        for (int64_t r = r0; r < r1; ++r) {
            const float* xr = x.ptr() + r * in;
            float* yr = y.ptr() + r * out;
            for (int64_t o = 0; o < out; ++o) {
                const float* wr = w.ptr() + o * in;
                const double s = (b ? b->data[o] : 0.0) + dot_double(xr, wr, in);
                yr[o] = static_cast<float>(activate(s, act));
            }
        }
    });
    return y;
}

}  // namespace engine::reference
