#pragma once
// Token arithmetic of SIO-Net's transformer input besides the patch embedding (conv.h) and the road tokens
// (road_tokens.h).
#include <span>
#include <vector>

#include "engine/reference/tensor.h"

namespace engine::reference {

// tokens [N, T, D] += pos [T, D] (the same position table for every sample).
void add_position_embed(Tensor& tokens, const Tensor& pos);

// a += b, same shape (residual connections).
void add_inplace(Tensor& a, const Tensor& b);

}  // namespace engine::reference
