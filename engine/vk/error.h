#pragma once
// Errors of the Vulkan runtime. Every VkResult is checked; failures become engine::vk::Error with the call.
#include <vulkan/vulkan.h>

#include <stdexcept>
#include <string>

namespace engine::vk {

class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// No Vulkan device can be used: no driver, none present, the one asked for (--device, SIO_VK_DEVICE) absent, or
// the chosen one lacking what the engine needs (Vulkan 1.2, a compute queue) or failing to open. An environment
// problem the user fixes (sio-mapper's exit code 4); every other Error is a failure of the engine itself.
class NoDeviceError : public Error {
public:
    using Error::Error;
};

// "VK_ERROR_OUT_OF_DEVICE_MEMORY" etc.
const char* result_name(VkResult r);

// Throws Error("<what>: <result name>") unless r is VK_SUCCESS.
inline void check(VkResult r, const char* what) {
    if (r != VK_SUCCESS) throw Error(std::string(what) + ": " + result_name(r));
}

}  // namespace engine::vk
