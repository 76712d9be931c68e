#include "engine/reference/road_tokens.h"

#include <string>

namespace engine::reference {

Tensor road_token_embed(std::span<const float> coeffs, int64_t n, const std::vector<double>& scale,
                        const Tensor& weight, const Tensor& bias) {
    expect_rank(weight, 2, "road_token_embed weight");
    const int64_t r = weight.dim(0), d = weight.dim(1);
    if (bias.shape != weight.shape || static_cast<int64_t>(scale.size()) != r ||
        static_cast<int64_t>(coeffs.size()) != n * r) {
        throw Error("road_token_embed: " + std::to_string(coeffs.size()) + " coefficients for " + std::to_string(n) +
                    " samples, " + std::to_string(scale.size()) + " scales, weight " + to_string(weight.shape) +
                    ", bias " + to_string(bias.shape));
    }
    Tensor out({n, r, d});
    for (int64_t b = 0; b < n; ++b)
        for (int64_t k = 0; k < r; ++k) {
            const double ck = static_cast<double>(coeffs[b * r + k]) * scale[k];
            for (int64_t i = 0; i < d; ++i) {
                out.data[(b * r + k) * d + i] = static_cast<float>(ck * weight.data[k * d + i] + bias.data[k * d + i]);
            }
        }
    return out;
}

}  // namespace engine::reference
