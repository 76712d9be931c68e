#pragma once
// Token embeddings of SIO-Net's transformer input besides the patch embedding (conv.h).
#include <span>
#include <vector>

#include "engine/reference/tensor.h"

namespace engine::reference {

// Road-shape tokens: coeffs [N, R] (R scalars per sample), scale [R], weight [R, D], bias [R, D] ->
// [N, R, D] with token k = (coeffs[n, k] scale[k]) weight[k] + bias[k].
Tensor road_token_embed(std::span<const float> coeffs, int64_t n, const std::vector<double>& scale,
                        const Tensor& weight, const Tensor& bias);

// tokens [N, T, D] += pos [T, D] (the same position table for every sample).
void add_position_embed(Tensor& tokens, const Tensor& pos);

// a += b, same shape (residual connections).
void add_inplace(Tensor& a, const Tensor& b);

}  // namespace engine::reference
