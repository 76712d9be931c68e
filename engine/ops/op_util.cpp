#include "engine/ops/op_util.h"

namespace engine::ops::detail {

const vk::Kernel& compute_kernel(vk::Context& ctx, const std::string& shader, std::vector<vk::Binding> bindings,
                                 uint32_t push_bytes, std::vector<uint32_t> spec, uint32_t local) {
    vk::KernelDesc d;
    d.shader = shader;
    d.bindings = std::move(bindings);
    d.push_bytes = push_bytes;
    d.local_size = {local, 1, 1};
    d.spec = std::move(spec);
    return ctx.kernels().get(d);
}

void need_bytes(const vk::BufferSlice& slice, uint64_t bytes, const char* what) {
    if (slice.size < bytes)
        throw vk::Error(std::string(what) + ": buffer of " + std::to_string(slice.size) + " bytes, needs " +
                        std::to_string(bytes));
}

}  // namespace engine::ops::detail
