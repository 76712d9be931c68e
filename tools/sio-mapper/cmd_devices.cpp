#include "commands.h"
#include "tools/pipeline/device_options.h"

#include "engine/ops/variant.h"
#include "engine/vk/context.h"

#include <cstdio>
#include <cstdlib>

namespace sio_cli {
namespace {

std::string version(uint32_t v) {
    return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) + "." +
           std::to_string(VK_API_VERSION_PATCH(v));
}

int run_devices(const Global& g) {
    const auto devices = engine::vk::list_devices();
    const auto options = context_options(g.device, g.validation);
    const uint32_t chosen = engine::vk::choose_device(devices, options);
    std::printf("Vulkan devices:\n");
    for (const auto& d : devices)
        std::printf("  %c %u: %s (%s, Vulkan %s)\n", d.index == chosen ? '*' : ' ', d.index, d.name.c_str(),
                    engine::vk::device_class_name(d.device_class), version(d.api_version).c_str());
    const auto& d = devices[chosen];
    std::printf("\nchosen: %u: %s\n", d.index, d.name.c_str());
    std::printf("  driver                     %s\n", d.driver.c_str());
    std::printf("  kernel variant             %s\n",
                engine::ops::variant_name(engine::ops::resolve(engine::ops::Variant::Auto, d)));
    std::printf("  subgroup size              %u (arithmetic %s, shuffle %s)\n", d.subgroup_size,
                d.subgroup_arithmetic ? "yes" : "no", d.subgroup_shuffle ? "yes" : "no");
    std::printf("  shared memory / workgroup  %u KiB, %u invocations\n", d.max_shared_memory_bytes / 1024,
                d.max_workgroup_invocations);
    std::printf("  storage buffer range       %llu MiB\n",
                static_cast<unsigned long long>(d.max_storage_buffer_range >> 20));
    std::printf("  uniform buffer range       %u KiB\n", d.max_uniform_buffer_range / 1024);
    std::printf("  texel buffer elements      %u Mi\n", d.max_texel_buffer_elements >> 20);
    std::printf("  push constants             %u B\n", d.max_push_constants_bytes);
    std::printf("  device-local memory        %.1f GiB%s\n", static_cast<double>(d.device_local_bytes) / (1ull << 30),
                d.unified_memory ? " (unified with host)" : "");
    std::printf("  fp16 arithmetic / storage  %s / %s\n", d.shader_float16 ? "yes" : "no",
                d.storage_16bit ? "yes" : "no");
    std::printf("  timestamps                 %s (period %.3g ns)\n", d.timestamps ? "yes" : "no",
                d.timestamp_period_ns);
    // Creating the context proves the device works (and runs validation when asked).
    engine::vk::Context ctx(options);
    std::printf("  status                     ready\n");
    return kOk;
}

}  // namespace

Runner add_devices(CLI::App& app, const Global& global) {
    (void)app;
    return [&global] { return run_devices(global); };
}

}  // namespace sio_cli
