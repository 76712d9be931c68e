#pragma once
// The Vulkan context options of a command: the environment (SIO_VK_*), overridden by --device / --validation.
#include "engine/vk/context.h"

#include <string>

namespace pipeline {
// device: an index ("1") or a name substring ("nvidia"); empty keeps the environment's choice.
engine::vk::ContextOptions context_options(const std::string& device, bool validation);
}  // namespace pipeline
