#pragma once
// Convolutions in NCHW with the PyTorch weight layouts; sums accumulate in double.
#include <cstdint>

#include "engine/reference/activation.h"
#include "engine/reference/tensor.h"

namespace engine::reference {

// torch.nn.Conv2d(groups=1): x [N, C, H, W], w [OC, C, KH, KW], bias [OC] or null; the same stride and zero
// padding on both axes. Output [N, OC, (H + 2 pad - KH) / stride + 1, (W + 2 pad - KW) / stride + 1].
Tensor conv2d(const Tensor& x, const Tensor& w, const Tensor* bias, int64_t stride, int64_t pad,
              const ActivationSpec& act = {});

// torch.nn.ConvTranspose2d(groups=1, output_padding=0, dilation=1): x [N, IC, H, W], w [IC, OC, KH, KW],
// bias [OC] or null. Output [N, OC, (H - 1) stride - 2 pad + KH, (W - 1) stride - 2 pad + KW].
Tensor conv_transpose2d(const Tensor& x, const Tensor& w, const Tensor* bias, int64_t stride, int64_t pad);

// torch.nn.PixelShuffle(r): x [N, C r^2, H, W] -> [N, C, H r, W r] with
// out[n, c, h r + i, w r + j] = x[n, c r^2 + i r + j, h, w].
Tensor pixel_shuffle(const Tensor& x, int64_t r);

// The sub-pixel form of a ConvTranspose2d with kernel 2, stride 2, padding 0: a KxK convolution (odd K,
// padding K/2) to 4 OC channels followed by pixel_shuffle(2) gives the same output when only the centre tap
// is non-zero. Converts w_t [IC, OC, 2, 2], b_t [OC] (may be null) to w [4 OC, IC, K, K], b [4 OC].
struct ConvWeights {
    Tensor weight;
    Tensor bias;
};
ConvWeights conv_transpose2x2_as_subpixel(const Tensor& w_t, const Tensor* b_t, int64_t kernel);

// Folds an inference batch norm y = gamma (z - mean) / sqrt(var + eps) + beta that follows z = conv(x, w) + b
// into the convolution. w [OC, ...], b [OC] or null; the norm tensors are [OC].
ConvWeights fold_batch_norm(const Tensor& w, const Tensor* b, const Tensor& gamma, const Tensor& beta,
                            const Tensor& mean, const Tensor& var, double eps);

}  // namespace engine::reference
