#pragma once
// Device-specific kernel choices, all in one place. CPU devices (lavapipe) get kernels without shared memory
// that read vec4 texels and keep big register tiles; GPUs get shared-memory tiled kernels. Both are correct on
// every device (the tests run both on lavapipe); only speed differs.
#include "engine/vk/context.h"

#include <optional>
#include <string_view>

namespace engine::ops {

enum class Variant { Auto, Cpu, Gpu };

// The variant `requested` resolves to on this device (Auto: by device class).
Variant resolve(Variant requested, const vk::DeviceInfo& device);
const char* variant_name(Variant v);
// The inverse of variant_name ("auto", "cpu", "gpu"); nothing for any other text.
std::optional<Variant> parse_variant(std::string_view name);

// Activation codes shared with shaders/common/activation.glsl.
enum class Activation : uint32_t { None = 0, Relu = 1, Gelu = 2, Sigmoid = 3, Silu = 4 };

// Elements rounded up to whole vec4s: every tensor row in the engine has a pitch that is a multiple of 4 floats.
constexpr uint32_t pad4(uint32_t n) { return (n + 3u) & ~3u; }
constexpr uint32_t div_up(uint32_t a, uint32_t b) { return (a + b - 1) / b; }

}  // namespace engine::ops
