#pragma once
// Internal: what the ops share when they make a kernel and check a buffer before recording a dispatch.
#include "engine/vk/recorder.h"
#include "shaders/variants.h"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace engine::ops::detail {

// Invocations per work group of the 1-D kernels.
constexpr uint32_t kLocal = 64;

// A shader variant's registry name, checked against shaders.cmake when the op compiles: a name that is not a
// variant makes the call ill-formed (consteval), so a missing variant fails the build, not a run.
consteval std::string_view variant(std::string_view name) {
    if (!shaders::has_variant(name)) throw "no such shader variant in shaders/shaders.cmake";
    return name;
}

// The kernel of `shader` (a name of shaders/shaders.cmake) with 1-D work groups of `local` invocations.
const vk::Kernel& compute_kernel(vk::Context& ctx, const std::string& shader, std::vector<vk::Binding> bindings,
                                 uint32_t push_bytes, std::vector<uint32_t> spec = {}, uint32_t local = kLocal);

// vk::Error naming `what` when the slice holds fewer than `bytes`.
void need_bytes(const vk::BufferSlice& slice, uint64_t bytes, const char* what);

}  // namespace engine::ops::detail
