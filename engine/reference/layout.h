#pragma once
// Data movement between the image layout (NCHW) and the token layout ([N, tokens, channels]).
#include <cstdint>
#include <vector>

#include "engine/reference/tensor.h"

namespace engine::reference {

// [N, C, H, W] -> [N, H W, C]; token t = y W + x (row-major over the grid).
Tensor image_to_tokens(const Tensor& x);
// [N, T, C] with T = h w -> [N, C, h, w]; the inverse of image_to_tokens.
Tensor tokens_to_image(const Tensor& x, int64_t h, int64_t w);
// Tokens [first, first + count) of [N, T, C] -> [N, count, C].
Tensor slice_tokens(const Tensor& x, int64_t first, int64_t count);
// Concatenation along dimension 1 of tensors that agree on every other dimension (torch.cat(dim=1)).
Tensor concat_channels(const std::vector<const Tensor*>& parts);
// [N, ...] -> [N, prod(...)] in row-major order (torch.flatten(x, 1)).
Tensor flatten(const Tensor& x);
// Same values, new shape with the same element count (torch.reshape).
Tensor reshape(Tensor x, Shape shape);

}  // namespace engine::reference
