#pragma once
// Normalisations of images; statistics in double, biased variance (as PyTorch normalises). Layer norm:
// layernorm.h.
#include <cstdint>

#include "engine/reference/tensor.h"

namespace engine::reference {

// torch.nn.GroupNorm(groups, C, affine=True) on [N, C, H, W]: statistics over (C / groups, H, W) per sample.
Tensor group_norm(const Tensor& x, int64_t groups, const Tensor& gamma, const Tensor& beta, double eps);

// torch.nn.InstanceNorm2d(C, affine=True): group_norm with one channel per group.
Tensor instance_norm(const Tensor& x, const Tensor& gamma, const Tensor& beta, double eps);

// torch.nn.BatchNorm2d in eval mode on [N, C, H, W] with running statistics (unfolded; see fold_batch_norm).
Tensor batch_norm_inference(const Tensor& x, const Tensor& gamma, const Tensor& beta, const Tensor& mean,
                            const Tensor& var, double eps);

}  // namespace engine::reference
