#pragma once
// Multi-head self-attention as torch.nn.MultiheadAttention(batch_first=True) computes it.
#include <cstdint>

#include "engine/reference/tensor.h"

namespace engine::reference {

// softmax(Q K^T / sqrt(dh)) V per head. q, k, v [N, T, D] with heads | D; head h owns columns
// [h dh, (h + 1) dh), dh = D / heads. Scores of one query row live in a double buffer of T values (the
// T x T matrix is never stored); the softmax subtracts the row maximum so exp never overflows.
Tensor scaled_dot_product_attention(const Tensor& q, const Tensor& k, const Tensor& v, int64_t heads);

// x [N, T, D] -> out_proj(attention(x W_q^T + b_q, x W_k^T + b_k, x W_v^T + b_v)).
// in_proj_w [3D, D] holds W_q, W_k, W_v stacked in that order (nn.MultiheadAttention.in_proj_weight),
// in_proj_b [3D] likewise; out_w [D, D], out_b [D]. Biases may be null.
Tensor multi_head_self_attention(const Tensor& x, const Tensor& in_proj_w, const Tensor* in_proj_b, const Tensor& out_w,
                                 const Tensor* out_b, int64_t heads);

// Stacks separate projections (each [D, D] or [D]) into the in_proj layout above, for models that keep
// q_proj / k_proj / v_proj apart.
Tensor stack_qkv(const Tensor& q, const Tensor& k, const Tensor& v);

}  // namespace engine::reference
