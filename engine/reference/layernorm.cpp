#include "engine/reference/layernorm.h"

#include <cmath>
#include <string>

namespace engine::reference {
Tensor layer_norm(const Tensor& x, const Tensor& gamma, const Tensor& beta, double eps) {
    if (x.rank() < 1) throw Error("layer_norm: input has rank 0");
    const int64_t c = x.dim(-1);
    expect_vector(gamma, c, "layer_norm gamma");
    expect_vector(beta, c, "layer_norm beta");
    Tensor y(x.shape);
    const int64_t rows = c == 0 ? 0 : x.numel() / c;
    for (int64_t r = 0; r < rows; ++r) {
        const float* xr = x.ptr() + r * c;
        double mean = 0.0;
        for (int64_t i = 0; i < c; ++i) mean += xr[i];
        mean /= static_cast<double>(c);
        // Two passes: the variance of centred values does not cancel catastrophically.
        double var = 0.0;
        for (int64_t i = 0; i < c; ++i) var += (xr[i] - mean) * (xr[i] - mean);
        var /= static_cast<double>(c);
        const double inv = 1.0 / std::sqrt(var + eps);
        float* yr = y.ptr() + r * c;
        for (int64_t i = 0; i < c; ++i) yr[i] = static_cast<float>((xr[i] - mean) * inv * gamma.data[i] + beta.data[i]);
    }
    return y;
}

}  // namespace engine::reference
