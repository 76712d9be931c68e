#pragma once
// The SPIR-V of every shader variant, compiled at build time from shaders/*.comp (see shaders.cmake).
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace shaders {
// The SPIR-V words of a variant, or an empty span when no variant has that name.
std::span<const uint32_t> find(std::string_view name);
// Every registered variant name.
std::vector<std::string_view> names();
}  // namespace shaders
