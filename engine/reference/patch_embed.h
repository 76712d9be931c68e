#pragma once
// The patch embedding of a vision transformer (ViT), the reference of ops::PatchEmbed.
#include "engine/reference/tensor.h"

namespace engine::reference {

// Non-overlapping patch embedding: conv2d with kernel = stride = patch, no padding, then one token per patch in
// row-major patch order. x [N, C, H, W], w [D, C, P, P], b [D] -> [N, (H/P)(W/P), D].
Tensor patch_embed(const Tensor& x, const Tensor& w, const Tensor* b);

}  // namespace engine::reference
