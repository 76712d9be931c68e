#include "engine/vk/detail.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <sstream>

namespace engine::vk {

const char* device_class_name(DeviceClass c) {
    switch (c) {
        case DeviceClass::DiscreteGpu: return "discrete GPU";
        case DeviceClass::IntegratedGpu: return "integrated GPU";
        case DeviceClass::VirtualGpu: return "virtual GPU";
        case DeviceClass::Cpu: return "CPU (software)";
        default: return "other";
    }
}

namespace detail {

std::vector<VkPhysicalDevice> physical_devices(VkInstance instance) {
    // A driver that cannot list its devices leaves none usable.
    auto enumerate = [](VkResult r) {
        if (r != VK_SUCCESS && r != VK_INCOMPLETE)
            throw NoDeviceError(std::string("vkEnumeratePhysicalDevices: ") + result_name(r));
    };
    uint32_t n = 0;
    enumerate(vkEnumeratePhysicalDevices(instance, &n, nullptr));
    std::vector<VkPhysicalDevice> out(n);
    if (n > 0) enumerate(vkEnumeratePhysicalDevices(instance, &n, out.data()));
    out.resize(n);
    return out;
}

DeviceInfo describe(VkPhysicalDevice device, uint32_t index) {
    VkPhysicalDeviceSubgroupProperties subgroup{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
    VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
    VkPhysicalDeviceIDProperties id{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ID_PROPERTIES};
    subgroup.pNext = &driver;
    driver.pNext = &id;
    VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
    props.pNext = &subgroup;
    vkGetPhysicalDeviceProperties2(device, &props);
    const VkPhysicalDeviceLimits& lim = props.properties.limits;

    VkPhysicalDeviceVulkan11Features f11{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_FEATURES};
    VkPhysicalDeviceVulkan12Features f12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
    f11.pNext = &f12;
    VkPhysicalDeviceFeatures2 feats{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
    feats.pNext = &f11;
    if (props.properties.apiVersion >= VK_API_VERSION_1_2) vkGetPhysicalDeviceFeatures2(device, &feats);

    DeviceInfo info;
    info.index = index;
    info.name = props.properties.deviceName;
    switch (props.properties.deviceType) {
        case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: info.device_class = DeviceClass::DiscreteGpu; break;
        case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: info.device_class = DeviceClass::IntegratedGpu; break;
        case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: info.device_class = DeviceClass::VirtualGpu; break;
        case VK_PHYSICAL_DEVICE_TYPE_CPU: info.device_class = DeviceClass::Cpu; break;
        default: info.device_class = DeviceClass::Other; break;
    }
    info.api_version = props.properties.apiVersion;
    info.driver = std::string(driver.driverName) + " " + driver.driverInfo;
    info.subgroup_size = subgroup.subgroupSize;
    info.subgroup_arithmetic = (subgroup.supportedOperations & VK_SUBGROUP_FEATURE_ARITHMETIC_BIT) != 0;
    info.subgroup_shuffle = (subgroup.supportedOperations & VK_SUBGROUP_FEATURE_SHUFFLE_RELATIVE_BIT) != 0;
    info.max_shared_memory_bytes = lim.maxComputeSharedMemorySize;
    info.max_workgroup_invocations = lim.maxComputeWorkGroupInvocations;
    info.max_storage_buffer_range = lim.maxStorageBufferRange;
    info.max_uniform_buffer_range = lim.maxUniformBufferRange;
    info.max_texel_buffer_elements = lim.maxTexelBufferElements;
    info.max_push_constants_bytes = lim.maxPushConstantsSize;
    info.min_buffer_alignment = std::max({lim.minStorageBufferOffsetAlignment, lim.minUniformBufferOffsetAlignment,
                                          lim.minTexelBufferOffsetAlignment, VkDeviceSize{16}});
    info.timestamps = lim.timestampComputeAndGraphics == VK_TRUE;
    info.timestamp_period_ns = lim.timestampPeriod;
    info.shader_float16 = f12.shaderFloat16 == VK_TRUE;
    info.storage_16bit = f11.storageBuffer16BitAccess == VK_TRUE;
    info.shader_int64 = feats.features.shaderInt64 == VK_TRUE;
    std::memcpy(info.uuid.data(), id.deviceUUID, 16);

    VkPhysicalDeviceMaintenance3Properties m3{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES};
    VkPhysicalDeviceProperties2 p2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
    p2.pNext = &m3;
    vkGetPhysicalDeviceProperties2(device, &p2);
    info.max_allocation_bytes = m3.maxMemoryAllocationSize;

    VkPhysicalDeviceMemoryProperties mem{};
    vkGetPhysicalDeviceMemoryProperties(device, &mem);
    for (uint32_t h = 0; h < mem.memoryHeapCount; ++h)
        if (mem.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
            info.device_local_bytes += mem.memoryHeaps[h].size;
    const VkMemoryPropertyFlags unified = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT | VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                                          VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    for (uint32_t t = 0; t < mem.memoryTypeCount; ++t)
        if ((mem.memoryTypes[t].propertyFlags & unified) == unified) info.unified_memory = true;
    return info;
}

}  // namespace detail

std::vector<DeviceInfo> list_devices() {
    detail::InstanceHandles h = detail::create_instance(false);
    std::vector<DeviceInfo> out;
    try {
        const auto devices = detail::physical_devices(h.instance);
        for (uint32_t i = 0; i < devices.size(); ++i) out.push_back(detail::describe(devices[i], i));
    } catch (...) {
        detail::destroy_instance(h);
        throw;
    }
    detail::destroy_instance(h);
    return out;
}

namespace {
std::string lower(std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}
std::string roster(const std::vector<DeviceInfo>& devices) {
    std::ostringstream os;
    for (const auto& d : devices) os << (d.index ? ", " : "") << d.index << ": " << d.name;
    return os.str();
}
int class_rank(DeviceClass c) {
    switch (c) {
        case DeviceClass::DiscreteGpu: return 4;
        case DeviceClass::IntegratedGpu: return 3;
        case DeviceClass::VirtualGpu: return 2;
        case DeviceClass::Cpu: return 1;
        default: return 0;
    }
}
}  // namespace

uint32_t choose_device(const std::vector<DeviceInfo>& devices, const ContextOptions& options) {
    if (devices.empty())
        throw NoDeviceError(
            "no Vulkan device found: install a Vulkan driver (apt-get install mesa-vulkan-drivers for the "
            "lavapipe CPU device, or your GPU's driver)");
    if (options.device_index) {
        const int i = *options.device_index;
        if (i < 0 || i >= static_cast<int>(devices.size()))
            throw NoDeviceError("Vulkan device index " + std::to_string(i) + " is out of range: " +
                                std::to_string(devices.size()) + " device(s) present (" + roster(devices) + ")");
        return static_cast<uint32_t>(i);
    }
    if (!options.device_name.empty()) {
        for (const auto& d : devices)
            if (lower(d.name).find(lower(options.device_name)) != std::string::npos) return d.index;
        throw NoDeviceError("no Vulkan device name contains '" + options.device_name +
                            "' (present: " + roster(devices) + ")");
    }
    uint32_t best = 0;
    for (const auto& d : devices)
        if (class_rank(d.device_class) > class_rank(devices[best].device_class)) best = d.index;
    return best;
}

ContextOptions ContextOptions::from_env() {
    ContextOptions o;
    if (const char* d = std::getenv("SIO_VK_DEVICE"); d && *d) {
        char* end = nullptr;
        const long v = std::strtol(d, &end, 10);
        if (end && *end == '\0')
            o.device_index = static_cast<int>(v);
        else
            o.device_name = d;
    }
    if (const char* v = std::getenv("SIO_VK_VALIDATION"); v && *v && std::string(v) != "0") o.validation = true;
    if (const char* p = std::getenv("SIO_VK_PIPELINE_CACHE"); p && *p) {
        if (std::string(p) == "default") {
            const char* xdg = std::getenv("XDG_CACHE_HOME");
            const char* home = std::getenv("HOME");
            if (xdg && *xdg)
                o.pipeline_cache_path = std::string(xdg) + "/sio-mapper/pipelines.bin";
            else if (home && *home)
                o.pipeline_cache_path = std::string(home) + "/.cache/sio-mapper/pipelines.bin";
        } else {
            o.pipeline_cache_path = p;
        }
    }
    return o;
}

}  // namespace engine::vk
