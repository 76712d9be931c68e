#pragma once
// Layer norm, the reference of engine/ops/layernorm.h; statistics in double, biased variance (as PyTorch).
#include "engine/reference/tensor.h"

namespace engine::reference {

// torch.nn.LayerNorm(C) over the last dimension: (x - mean) / sqrt(var + eps) * gamma + beta; gamma, beta [C].
Tensor layer_norm(const Tensor& x, const Tensor& gamma, const Tensor& beta, double eps);

}  // namespace engine::reference
