#pragma once
// SIO-Net's road-shape tokens: three scalars of the OSM road fit, each embedded as a token
// (shaders/road_tokens.comp; reference: engine/reference/road_tokens.h).
#include "engine/ops/variant.h"
#include "engine/vk/recorder.h"

#include <array>

namespace engine::ops {

// h[tile][first_token + k][:] = (coeff[tile][k] * scale[k]) * w[k][:] + b[k][:] for the 3 road coefficients.
class RoadTokens {
public:
    RoadTokens(vk::Context& ctx, std::array<float, 3> scale);
    void record(vk::Recorder& rec, const vk::BufferSlice& coeffs, const vk::BufferSlice& w, const vk::BufferSlice& b,
                const vk::BufferSlice& h, uint32_t width, uint32_t first_token, uint32_t tokens, uint32_t tiles) const;

private:
    std::array<float, 3> scale_;
    const vk::Kernel* kernel_;
};

}  // namespace engine::ops
