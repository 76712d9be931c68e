#pragma once
// Internal to engine/vk: instance creation and device description shared by context.cpp and device_select.cpp.
#include "engine/vk/context.h"

namespace engine::vk::detail {

struct InstanceHandles {
    VkInstance instance = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
};

// Creates an instance (Vulkan 1.2), with the validation layer and a counting messenger when asked.
// Translates "no driver" into an Error that names the package to install.
InstanceHandles create_instance(bool validation);
void destroy_instance(InstanceHandles& h);

std::vector<VkPhysicalDevice> physical_devices(VkInstance instance);
DeviceInfo describe(VkPhysicalDevice device, uint32_t index);

}  // namespace engine::vk::detail
