#pragma once
// Road-shape tokens, the reference of engine/ops/road_tokens.h.
#include <span>
#include <vector>

#include "engine/reference/tensor.h"

namespace engine::reference {

// Road-shape tokens: coeffs [N, R] (R scalars per sample), scale [R], weight [R, D], bias [R, D] ->
// [N, R, D] with token k = (coeffs[n, k] scale[k]) weight[k] + bias[k].
Tensor road_token_embed(std::span<const float> coeffs, int64_t n, const std::vector<double>& scale,
                        const Tensor& weight, const Tensor& bias);

}  // namespace engine::reference
