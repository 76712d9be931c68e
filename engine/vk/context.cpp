#include "engine/vk/context.h"

#include "engine/vk/detail.h"
#include "engine/vk/kernel.h"

#include <atomic>
#include <cstdio>
#include <cstring>
#include <vector>

namespace engine::vk {
namespace {

std::atomic<uint64_t> g_validation_errors{0};
std::atomic<uint64_t> g_validation_warnings{0};

VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                          VkDebugUtilsMessageTypeFlagsEXT,
                                          const VkDebugUtilsMessengerCallbackDataEXT* data, void*) {
    if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) {
        ++g_validation_errors;
        std::fprintf(stderr, "vulkan validation error: %s\n", data->pMessage);
    } else if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
        ++g_validation_warnings;
        std::fprintf(stderr, "vulkan validation warning: %s\n", data->pMessage);
    }
    return VK_FALSE;
}

bool layer_present(const char* name) {
    uint32_t n = 0;
    vkEnumerateInstanceLayerProperties(&n, nullptr);
    std::vector<VkLayerProperties> layers(n);
    vkEnumerateInstanceLayerProperties(&n, layers.data());
    for (const auto& l : layers)
        if (std::strcmp(l.layerName, name) == 0) return true;
    return false;
}

constexpr const char* kNoDriver =
    "no Vulkan driver is installed or none could be loaded: install mesa-vulkan-drivers (the lavapipe CPU device) "
    "or your GPU's Vulkan driver";

}  // namespace

namespace detail {

InstanceHandles create_instance(bool validation) {
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "sio-mapper";
    app.pEngineName = "sio-mapper";
    app.apiVersion = VK_API_VERSION_1_2;
    std::vector<const char*> layers, extensions;
    if (validation) {
        if (!layer_present("VK_LAYER_KHRONOS_validation"))
            throw NoDeviceError(
                "Vulkan validation requested (SIO_VK_VALIDATION) but VK_LAYER_KHRONOS_validation is not "
                "installed: apt-get install vulkan-validationlayers");
        layers.push_back("VK_LAYER_KHRONOS_validation");
        extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    }
    VkDebugUtilsMessengerCreateInfoEXT mi{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    mi.messageSeverity =
        VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT;
    mi.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                     VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    mi.pfnUserCallback = on_message;
    VkInstanceCreateInfo ci{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    ci.pApplicationInfo = &app;
    ci.enabledLayerCount = static_cast<uint32_t>(layers.size());
    ci.ppEnabledLayerNames = layers.data();
    ci.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
    ci.ppEnabledExtensionNames = extensions.data();
    if (validation) ci.pNext = &mi;  // also covers instance creation and destruction
    InstanceHandles h;
    const VkResult r = vkCreateInstance(&ci, nullptr, &h.instance);
    if (r == VK_ERROR_INCOMPATIBLE_DRIVER || r == VK_ERROR_INITIALIZATION_FAILED) throw NoDeviceError(kNoDriver);
    if (r != VK_SUCCESS) throw NoDeviceError(std::string("vkCreateInstance: ") + result_name(r));
    if (validation) {
        auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(h.instance, "vkCreateDebugUtilsMessengerEXT"));
        if (create) check(create(h.instance, &mi, nullptr, &h.messenger), "vkCreateDebugUtilsMessengerEXT");
    }
    return h;
}

void destroy_instance(InstanceHandles& h) {
    if (h.messenger != VK_NULL_HANDLE) {
        auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(h.instance, "vkDestroyDebugUtilsMessengerEXT"));
        if (destroy) destroy(h.instance, h.messenger, nullptr);
        h.messenger = VK_NULL_HANDLE;
    }
    if (h.instance != VK_NULL_HANDLE) vkDestroyInstance(h.instance, nullptr);
    h.instance = VK_NULL_HANDLE;
}

}  // namespace detail

Context::Context(const ContextOptions& options) : pipeline_cache_path_(options.pipeline_cache_path) {
    detail::InstanceHandles h = detail::create_instance(options.validation);
    instance_ = h.instance;
    messenger_ = h.messenger;
    try {
        const auto devices = detail::physical_devices(instance_);
        if (devices.empty()) throw NoDeviceError(kNoDriver);
        std::vector<DeviceInfo> infos;
        for (uint32_t i = 0; i < devices.size(); ++i) infos.push_back(detail::describe(devices[i], i));
        const uint32_t chosen = choose_device(infos, options);
        physical_ = devices[chosen];
        info_ = infos[chosen];
        if (info_.api_version < VK_API_VERSION_1_2)
            throw NoDeviceError("Vulkan device '" + info_.name + "' supports only Vulkan " +
                                std::to_string(VK_API_VERSION_MAJOR(info_.api_version)) + "." +
                                std::to_string(VK_API_VERSION_MINOR(info_.api_version)) + "; 1.2 is required");
        vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);

        uint32_t nq = 0;
        vkGetPhysicalDeviceQueueFamilyProperties(physical_, &nq, nullptr);
        std::vector<VkQueueFamilyProperties> families(nq);
        vkGetPhysicalDeviceQueueFamilyProperties(physical_, &nq, families.data());
        // Prefer a compute-only family (async compute on GPUs), else any family with compute.
        int family = -1;
        for (uint32_t i = 0; i < nq; ++i)
            if ((families[i].queueFlags & VK_QUEUE_COMPUTE_BIT) && !(families[i].queueFlags & VK_QUEUE_GRAPHICS_BIT))
                family = static_cast<int>(i);
        for (uint32_t i = 0; i < nq && family < 0; ++i)
            if (families[i].queueFlags & VK_QUEUE_COMPUTE_BIT) family = static_cast<int>(i);
        if (family < 0) throw NoDeviceError("Vulkan device '" + info_.name + "' has no compute queue");
        queue_family_ = static_cast<uint32_t>(family);

        const float priority = 1.0f;
        VkDeviceQueueCreateInfo qi{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
        qi.queueFamilyIndex = queue_family_;
        qi.queueCount = 1;
        qi.pQueuePriorities = &priority;
        // Only features the device reports are enabled: fp16 arithmetic and 16-bit storage for the GPU fp16 path,
        // 64-bit integers for the CPU kernels' stores (a vec4 as two 64-bit words).
        VkPhysicalDeviceVulkan11Features f11{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_FEATURES};
        VkPhysicalDeviceVulkan12Features f12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
        f11.storageBuffer16BitAccess = info_.storage_16bit ? VK_TRUE : VK_FALSE;
        f12.shaderFloat16 = info_.shader_float16 ? VK_TRUE : VK_FALSE;
        f11.pNext = &f12;
        VkPhysicalDeviceFeatures2 f2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
        f2.features.shaderInt64 = info_.shader_int64 ? VK_TRUE : VK_FALSE;
        f2.pNext = &f11;
        VkDeviceCreateInfo di{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
        di.pNext = &f2;
        di.queueCreateInfoCount = 1;
        di.pQueueCreateInfos = &qi;
        if (const VkResult rd = vkCreateDevice(physical_, &di, nullptr, &device_); rd != VK_SUCCESS)
            throw NoDeviceError("Vulkan device '" + info_.name +
                                "' could not be opened: vkCreateDevice: " + result_name(rd));
        vkGetDeviceQueue(device_, queue_family_, 0, &queue_);
        kernels_ = std::make_unique<KernelCache>(*this, pipeline_cache_path_);
    } catch (...) {
        if (device_ != VK_NULL_HANDLE) vkDestroyDevice(device_, nullptr);
        detail::destroy_instance(h);
        throw;
    }
}

Context::~Context() {
    try {
        save_pipeline_cache();
    } catch (const std::exception& e) { std::fprintf(stderr, "warning: %s\n", e.what()); }
    kernels_.reset();
    if (device_ != VK_NULL_HANDLE) vkDestroyDevice(device_, nullptr);
    detail::InstanceHandles h{instance_, messenger_};
    detail::destroy_instance(h);
}

void Context::save_pipeline_cache() const {
    if (kernels_ && !pipeline_cache_path_.empty()) kernels_->save(pipeline_cache_path_);
}

uint32_t Context::memory_type(uint32_t type_bits, VkMemoryPropertyFlags required,
                              VkMemoryPropertyFlags preferred) const {
    int fallback = -1;
    for (uint32_t i = 0; i < memory_.memoryTypeCount; ++i) {
        if (!(type_bits & (1u << i))) continue;
        const VkMemoryPropertyFlags f = memory_.memoryTypes[i].propertyFlags;
        if ((f & required) != required) continue;
        if ((f & preferred) == preferred) return i;
        if (fallback < 0) fallback = static_cast<int>(i);
    }
    if (fallback < 0) throw Error("no Vulkan memory type with the required properties on '" + info_.name + "'");
    return static_cast<uint32_t>(fallback);
}

VkMemoryPropertyFlags Context::memory_flags(uint32_t type_index) const {
    return memory_.memoryTypes[type_index].propertyFlags;
}

uint64_t Context::validation_errors() { return g_validation_errors.load(); }
uint64_t Context::validation_warnings() { return g_validation_warnings.load(); }

}  // namespace engine::vk
