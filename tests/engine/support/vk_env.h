#pragma once
// One Vulkan context per test binary, created on first use with ContextOptions::from_env() (so SIO_VK_DEVICE
// and SIO_VK_VALIDATION apply). At the end of the binary the context is destroyed and, when validation is on,
// any validation error reported during the run fails the binary.
#include "engine/vk/context.h"

namespace sio_test {
engine::vk::Context& context();
// A test that provokes validation errors on purpose declares how many, so the final check still holds.
void expect_validation_errors(uint64_t n);
}  // namespace sio_test
