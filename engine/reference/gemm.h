#pragma once
// Matrix products with fused bias and activation; dot products accumulate in double.
#include "engine/reference/activation.h"
#include "engine/reference/tensor.h"

namespace engine::reference {

// C[M, N] = act(A[M, K] B[K, N] + bias[N]). bias may be null.
Tensor gemm(const Tensor& a, const Tensor& b, const Tensor* bias = nullptr, const ActivationSpec& act = {});

// y[..., out] = act(x[..., in] W^T + b) with the torch.nn.Linear layout W [out, in], b [out] (may be null).
// Any leading dimensions of x are kept.
Tensor linear(const Tensor& x, const Tensor& w, const Tensor* b = nullptr, const ActivationSpec& act = {});

}  // namespace engine::reference
