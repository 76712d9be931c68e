#include "engine/vk/context.h"
#include "engine/vk/kernel.h"
#include "vk_env.h"

#include <gtest/gtest.h>

#include <filesystem>

using namespace engine::vk;

TEST(Context, PicksADeviceAndReportsItsLimits) {
    Context& ctx = sio_test::context();
    const DeviceInfo& d = ctx.info();
    EXPECT_FALSE(d.name.empty());
    EXPECT_GE(d.api_version, VK_API_VERSION_1_2);
    EXPECT_GT(d.subgroup_size, 0u);
    EXPECT_GE(d.max_storage_buffer_range, 1u << 27);
    EXPECT_GT(d.max_push_constants_bytes, 64u);
}

TEST(DeviceChoice, PrefersGpusThenCpuAndHonoursExplicitChoices) {
    std::vector<DeviceInfo> devs(3);
    devs[0].index = 0, devs[0].name = "llvmpipe (LLVM 15.0.6, 256 bits)", devs[0].device_class = DeviceClass::Cpu;
    devs[1].index = 1, devs[1].name = "Intel(R) UHD Graphics", devs[1].device_class = DeviceClass::IntegratedGpu;
    devs[2].index = 2, devs[2].name = "NVIDIA H100", devs[2].device_class = DeviceClass::DiscreteGpu;
    EXPECT_EQ(choose_device(devs, {}), 2u);
    devs.pop_back();
    EXPECT_EQ(choose_device(devs, {}), 1u);
    ContextOptions by_name;
    by_name.device_name = "LLVMPIPE";
    EXPECT_EQ(choose_device(devs, by_name), 0u);
    ContextOptions by_index;
    by_index.device_index = 0;
    EXPECT_EQ(choose_device(devs, by_index), 0u);
}

TEST(DeviceChoice, WrongIndexOrNameOrNoDeviceIsAClearError) {
    std::vector<DeviceInfo> devs(1);
    devs[0].name = "llvmpipe";
    ContextOptions bad;
    bad.device_index = 5;
    try {
        choose_device(devs, bad);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("index 5 is out of range"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("llvmpipe"), std::string::npos) << e.what();
    }
    ContextOptions name;
    name.device_name = "radeon";
    EXPECT_THROW(choose_device(devs, name), Error);
    try {
        choose_device({}, {});
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("mesa-vulkan-drivers"), std::string::npos) << e.what();
    }
}

TEST(Context, ListsTheSameDeviceItChose) {
    const auto devices = list_devices();
    ASSERT_FALSE(devices.empty());
    const auto& chosen = sio_test::context().info();
    bool found = false;
    for (const auto& d : devices) found = found || (d.name == chosen.name && d.uuid == chosen.uuid);
    EXPECT_TRUE(found);
}

TEST(KernelCache, ReturnsOnePipelinePerKeyAndPersistsToDisk) {
    Context& ctx = sio_test::context();
    KernelDesc d;
    d.shader = "eltwise";
    d.bindings = {Binding::Storage, Binding::Storage, Binding::Storage};
    d.push_bytes = 12;
    d.local_size = {256, 1, 1};
    d.spec = {1, 0};
    const Kernel& a = ctx.kernels().get(d);
    const Kernel& b = ctx.kernels().get(d);
    EXPECT_EQ(&a, &b);
    KernelDesc other = d;
    other.spec = {2, 0};
    EXPECT_NE(&ctx.kernels().get(other), &a);
    KernelDesc wider = d;
    wider.local_size = {128, 1, 1};
    EXPECT_NE(&ctx.kernels().get(wider), &a);

    const auto path =
        std::filesystem::temp_directory_path() / ("sio_pipeline_cache_" + std::to_string(::getpid()) + ".bin");
    ctx.kernels().save(path.string());
    EXPECT_TRUE(std::filesystem::exists(path));
    EXPECT_GT(std::filesystem::file_size(path), 16u);  // at least the Vulkan cache header
    std::filesystem::remove(path);

    KernelDesc missing = d;
    missing.shader = "no_such_shader";
    EXPECT_THROW(ctx.kernels().get(missing), Error);
}

TEST(Validation, TheLayerCatchesAMisuseWhenOn) {
    if (!ContextOptions::from_env().validation) GTEST_SKIP() << "SIO_VK_VALIDATION is not set";
    Context& ctx = sio_test::context();
    const uint64_t before = Context::validation_errors();
    // A zero-sized buffer is invalid usage (VUID-VkBufferCreateInfo-size-00912).
    VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    bi.size = 0;
    bi.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
    VkBuffer b = VK_NULL_HANDLE;
    if (vkCreateBuffer(ctx.device(), &bi, nullptr, &b) == VK_SUCCESS && b != VK_NULL_HANDLE)
        vkDestroyBuffer(ctx.device(), b, nullptr);
    const uint64_t seen = Context::validation_errors() - before;
    EXPECT_GE(seen, 1u) << "the validation layer did not report an invalid vkCreateBuffer";
    sio_test::expect_validation_errors(seen);
}
