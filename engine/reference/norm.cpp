#include "engine/reference/norm.h"

#include <cmath>
#include <string>

namespace engine::reference {
Tensor group_norm(const Tensor& x, int64_t groups, const Tensor& gamma, const Tensor& beta, double eps) {
    expect_rank(x, 4, "group_norm input");
    const int64_t n = x.dim(0), c = x.dim(1), hw = x.dim(2) * x.dim(3);
    if (groups < 1 || c % groups != 0) {
        throw Error("group_norm: " + std::to_string(groups) + " groups for input " + to_string(x.shape));
    }
    expect_vector(gamma, c, "group_norm gamma");
    expect_vector(beta, c, "group_norm beta");
    Tensor y(x.shape);
    const int64_t per = c / groups, count = per * hw;
    for (int64_t b = 0; b < n; ++b)
        for (int64_t g = 0; g < groups; ++g) {
            const int64_t base = (b * c + g * per) * hw;  // the group is one contiguous block
            double mean = 0.0;
            for (int64_t k = 0; k < count; ++k) mean += x.data[base + k];
            mean /= static_cast<double>(count);
            double var = 0.0;
            for (int64_t k = 0; k < count; ++k) var += (x.data[base + k] - mean) * (x.data[base + k] - mean);
            var /= static_cast<double>(count);
            const double inv = 1.0 / std::sqrt(var + eps);
            for (int64_t k = 0; k < count; ++k) {
                const int64_t ch = g * per + k / hw;
                y.data[base + k] = static_cast<float>((x.data[base + k] - mean) * inv * gamma.data[ch] + beta.data[ch]);
            }
        }
    return y;
}

Tensor instance_norm(const Tensor& x, const Tensor& gamma, const Tensor& beta, double eps) {
    expect_rank(x, 4, "instance_norm input");
    return group_norm(x, x.dim(1), gamma, beta, eps);
}

Tensor batch_norm_inference(const Tensor& x, const Tensor& gamma, const Tensor& beta, const Tensor& mean,
                            const Tensor& var, double eps) {
    expect_rank(x, 4, "batch_norm input");
    const int64_t n = x.dim(0), c = x.dim(1), hw = x.dim(2) * x.dim(3);
    expect_vector(gamma, c, "batch_norm gamma");
    expect_vector(beta, c, "batch_norm beta");
    expect_vector(mean, c, "batch_norm running_mean");
    expect_vector(var, c, "batch_norm running_var");
    Tensor y(x.shape);
    for (int64_t b = 0; b < n; ++b)
        for (int64_t ch = 0; ch < c; ++ch) {
            const double scale = gamma.data[ch] / std::sqrt(static_cast<double>(var.data[ch]) + eps);
            const int64_t base = (b * c + ch) * hw;
            for (int64_t k = 0; k < hw; ++k) {
                y.data[base + k] = static_cast<float>((x.data[base + k] - mean.data[ch]) * scale + beta.data[ch]);
            }
        }
    return y;
}

}  // namespace engine::reference
