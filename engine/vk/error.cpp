#include "engine/vk/error.h"

namespace engine::vk {

const char* result_name(VkResult r) {
    switch (r) {
#define SIO_CASE(x) \
    case x:         \
        return #x;
        SIO_CASE(VK_SUCCESS)
        SIO_CASE(VK_NOT_READY)
        SIO_CASE(VK_TIMEOUT)
        SIO_CASE(VK_INCOMPLETE)
        SIO_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
        SIO_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
        SIO_CASE(VK_ERROR_INITIALIZATION_FAILED)
        SIO_CASE(VK_ERROR_DEVICE_LOST)
        SIO_CASE(VK_ERROR_MEMORY_MAP_FAILED)
        SIO_CASE(VK_ERROR_LAYER_NOT_PRESENT)
        SIO_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
        SIO_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
        SIO_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
        SIO_CASE(VK_ERROR_TOO_MANY_OBJECTS)
        SIO_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
        SIO_CASE(VK_ERROR_FRAGMENTED_POOL)
        SIO_CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
        SIO_CASE(VK_ERROR_INVALID_SHADER_NV)
#undef SIO_CASE
        default:
            return "VK_ERROR_UNKNOWN";
    }
}

}  // namespace engine::vk
