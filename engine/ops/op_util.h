#pragma once
// Internal: what the ops share when they make a kernel and check a buffer before recording a dispatch.
#include "engine/vk/recorder.h"

#include <cstdint>
#include <string>
#include <vector>

namespace engine::ops::detail {

// Invocations per work group of the 1-D kernels.
constexpr uint32_t kLocal = 64;

// The kernel of `shader` (a name of shaders/shaders.cmake) with 1-D work groups of `local` invocations.
const vk::Kernel& compute_kernel(vk::Context& ctx, const std::string& shader, std::vector<vk::Binding> bindings,
                                 uint32_t push_bytes, std::vector<uint32_t> spec = {}, uint32_t local = kLocal);

// vk::Error naming `what` when the slice holds fewer than `bytes`.
void need_bytes(const vk::BufferSlice& slice, uint64_t bytes, const char* what);

}  // namespace engine::ops::detail
