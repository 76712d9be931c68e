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

// A variant's registry name, composed in a fixed buffer so that it can be composed at compile time too (the
// static checks that every variant an op can ask for exists) and at run time by the same code.
struct ShaderName {
    char text[40] = {};
    size_t size = 0;
    constexpr ShaderName& add(std::string_view part) {
        for (const char c : part) text[size++] = c;
        return *this;
    }
    constexpr ShaderName& add(uint32_t number) {  // decimal, as shaders.cmake writes variant numbers
        char digits[10];
        size_t n = 0;
        do digits[n++] = static_cast<char>('0' + number % 10);
        while (number /= 10);
        while (n) text[size++] = digits[--n];
        return *this;
    }
    constexpr std::string_view view() const { return {text, size}; }
};

// The kernel of `shader` (a name of shaders/shaders.cmake) with 1-D work groups of `local` invocations.
const vk::Kernel& compute_kernel(vk::Context& ctx, const std::string& shader, std::vector<vk::Binding> bindings,
                                 uint32_t push_bytes, std::vector<uint32_t> spec = {}, uint32_t local = kLocal);

// vk::Error naming `what` when the slice holds fewer than `bytes`.
void need_bytes(const vk::BufferSlice& slice, uint64_t bytes, const char* what);

}  // namespace engine::ops::detail
