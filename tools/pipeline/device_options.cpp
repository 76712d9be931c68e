#include "device_options.h"

#include <cstdlib>

namespace pipeline {

engine::vk::ContextOptions context_options(const std::string& device, bool validation) {
    engine::vk::ContextOptions o = engine::vk::ContextOptions::from_env();
    if (!device.empty()) {
        char* end = nullptr;
        const long v = std::strtol(device.c_str(), &end, 10);
        o.device_index.reset();
        o.device_name.clear();
        if (end && *end == '\0')
            o.device_index = static_cast<int>(v);
        else
            o.device_name = device;
    }
    o.validation = o.validation || validation;
    return o;
}

}  // namespace pipeline
