#pragma once
// SIO-Net's input: uint8 RGB tiles normalised into fp32 planes (shaders/input_prep.comp).
#include "engine/ops/variant.h"
#include "engine/vk/recorder.h"

#include <array>

namespace engine::ops {

// uint8 RGB HWC tiles (bytes packed in words) -> normalized fp32 NCHW [tiles, 3, H, W]:
// x = (byte / 255 - mean[c]) / std[c].
class InputPrep {
public:
    InputPrep(vk::Context& ctx, std::array<float, 3> mean, std::array<float, 3> std);
    void record(vk::Recorder& rec, const vk::BufferSlice& bytes, const vk::BufferSlice& x, uint32_t pixels,
                uint32_t tiles) const;

private:
    std::array<float, 3> mean_, inv_std_;
    const vk::Kernel* kernel_;
};

}  // namespace engine::ops
