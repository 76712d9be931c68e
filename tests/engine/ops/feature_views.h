#pragma once
// Test helpers for ops over feature maps: reference tensors and their placement in an engine buffer through a
// FeatureView (a layout, a channel range of a wider buffer, a tile stride).
#include "engine/ops/im2col.h"
#include "engine/reference/tensor.h"

#include <random>
#include <vector>

namespace sio_test {

inline engine::reference::Tensor random_tensor(engine::reference::Shape shape, std::mt19937& rng) {
    std::uniform_real_distribution<float> d(-1.0f, 1.0f);
    engine::reference::Tensor t(std::move(shape));
    for (float& v : t.data) v = d(rng);
    return t;
}

// Places an NCHW tensor in a buffer through a view (other floats stay as `fill`).
inline std::vector<float> place(const engine::reference::Tensor& x, const engine::ops::FeatureView& v, size_t floats,
                                float fill = 0.0f) {
    std::vector<float> buf(floats, fill);
    const int64_t n = x.dim(0), c = x.dim(1), hw = x.dim(2) * x.dim(3);
    for (int64_t t = 0; t < n; ++t)
        for (int64_t ch = 0; ch < c; ++ch)
            for (int64_t p = 0; p < hw; ++p) {
                const size_t i = v.layout == engine::ops::FeatureLayout::Nchw
                                     ? v.base + t * v.tile_stride + ch * v.cpitch + p
                                     : v.base + t * v.tile_stride + p * v.cpitch + ch;
                buf[i] = x.data[((t * c) + ch) * hw + p];
            }
    return buf;
}

}  // namespace sio_test
