#pragma once
// The Vulkan instance, the chosen physical device, its logical device and compute queue.
#include "engine/vk/error.h"
#include "engine/vk/handle.h"

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace engine::vk {

class KernelCache;

enum class DeviceClass { DiscreteGpu, IntegratedGpu, VirtualGpu, Cpu, Other };
const char* device_class_name(DeviceClass c);

// What the engine needs to know about a device (printed by `sio-mapper devices`).
struct DeviceInfo {
    uint32_t index = 0;
    std::string name;
    DeviceClass device_class = DeviceClass::Other;
    uint32_t api_version = 0;
    std::string driver;
    uint32_t subgroup_size = 0;
    bool subgroup_arithmetic = false;
    bool subgroup_shuffle = false;
    uint32_t max_shared_memory_bytes = 0;
    uint32_t max_workgroup_invocations = 0;
    uint64_t max_storage_buffer_range = 0;
    uint32_t max_uniform_buffer_range = 0;
    uint32_t max_texel_buffer_elements = 0;
    uint32_t max_push_constants_bytes = 0;
    uint64_t min_buffer_alignment = 0;  // max of the storage/uniform/texel offset alignments
    uint64_t max_allocation_bytes = 0;
    uint64_t device_local_bytes = 0;
    bool unified_memory = false;  // a device-local memory type that is also host-visible and coherent
    bool shader_float16 = false;  // fp16 arithmetic in shaders
    bool storage_16bit = false;   // fp16 storage buffers
    bool shader_int64 = false;    // 64-bit integers in shaders (the CPU kernels store vec4s as 64-bit pairs)
    bool timestamps = false;
    double timestamp_period_ns = 1.0;
    std::array<uint8_t, 16> uuid{};

    bool is_gpu() const {
        return device_class == DeviceClass::DiscreteGpu || device_class == DeviceClass::IntegratedGpu;
    }
};

struct ContextOptions {
    std::optional<int> device_index;  // explicit choice by index in enumeration order
    std::string device_name;          // or by case-insensitive substring of the device name
    bool validation = false;          // VK_LAYER_KHRONOS_validation + a messenger that counts errors
    std::string pipeline_cache_path;  // persisted VkPipelineCache; empty = in memory only

    // SIO_VK_DEVICE (an index or a name substring), SIO_VK_VALIDATION=1, SIO_VK_PIPELINE_CACHE (a path,
    // or "default" for $XDG_CACHE_HOME/sio-mapper/).
    static ContextOptions from_env();
};

// Every Vulkan device the loader reports, in enumeration order. Throws Error with an install hint when no
// driver is present.
std::vector<DeviceInfo> list_devices();

// Index of the device the rules pick: the explicit choice if any, else the best class
// (discrete > integrated > virtual > cpu), ties broken by enumeration order.
uint32_t choose_device(const std::vector<DeviceInfo>& devices, const ContextOptions& options);

class Context {
public:
    explicit Context(const ContextOptions& options = ContextOptions::from_env());
    ~Context();
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;

    VkDevice device() const { return device_; }
    VkPhysicalDevice physical_device() const { return physical_; }
    VkQueue queue() const { return queue_; }
    uint32_t queue_family() const { return queue_family_; }
    const DeviceInfo& info() const { return info_; }
    KernelCache& kernels() { return *kernels_; }

    // A memory type index among type_bits having all of `required`; prefers types that also have `preferred`.
    uint32_t memory_type(uint32_t type_bits, VkMemoryPropertyFlags required, VkMemoryPropertyFlags preferred) const;
    VkMemoryPropertyFlags memory_flags(uint32_t type_index) const;

    // Writes the pipeline cache to its path (atomically); also done by the destructor.
    void save_pipeline_cache() const;

    // Validation messages of severity error seen by any context of this process (stays after destruction, so
    // tests can check it after the device and instance are gone).
    static uint64_t validation_errors();
    static uint64_t validation_warnings();

private:
    VkInstance instance_ = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
    VkPhysicalDevice physical_ = VK_NULL_HANDLE;
    VkDevice device_ = VK_NULL_HANDLE;
    VkQueue queue_ = VK_NULL_HANDLE;
    uint32_t queue_family_ = 0;
    DeviceInfo info_;
    VkPhysicalDeviceMemoryProperties memory_{};
    std::string pipeline_cache_path_;
    std::unique_ptr<KernelCache> kernels_;  // destroyed before the device
};

}  // namespace engine::vk
