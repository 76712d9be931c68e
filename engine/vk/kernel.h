#pragma once
// Compute kernels: a shader variant (from the build-time registry), its bindings, push-constant size, local
// size and specialization constants make one pipeline; the cache builds each once per context and keeps a
// VkPipelineCache that can be persisted to disk.
#include "engine/vk/context.h"

#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace engine::vk {

enum class Binding : uint8_t {
    Storage,     // storage buffer (read or write)
    TexelF32x4,  // uniform texel buffer, RGBA32F: `uniform samplerBuffer`, read with texelFetch as vec4
    TexelF16x4,  // uniform texel buffer, RGBA16F (the fp16 storage path)
};

struct KernelDesc {
    std::string shader;                            // registry name of the SPIR-V variant
    std::vector<Binding> bindings;                 // binding i of set 0
    uint32_t push_bytes = 0;                       // push-constant block size
    std::array<uint32_t, 3> local_size{64, 1, 1};  // specialization constants 0, 1, 2 (local_size_{x,y,z}_id)
    std::vector<uint32_t> spec;                    // specialization constants 3, 4, ...

    bool operator<(const KernelDesc& o) const;
};

class Kernel {
public:
    Kernel(Context& ctx, VkPipelineCache cache, KernelDesc desc);
    const KernelDesc& desc() const { return desc_; }
    VkPipeline pipeline() const { return pipeline_.get(); }
    VkPipelineLayout layout() const { return layout_.get(); }
    VkDescriptorSetLayout set_layout() const { return set_layout_.get(); }
    double create_ms() const { return create_ms_; }

private:
    KernelDesc desc_;
    UniqueSetLayout set_layout_;
    UniquePipelineLayout layout_;
    UniquePipeline pipeline_;
    double create_ms_ = 0.0;
};

class KernelCache {
public:
    KernelCache(Context& ctx, const std::string& persisted_path);
    ~KernelCache();
    // The kernel for desc, created on first use. The reference stays valid for the cache's lifetime.
    const Kernel& get(const KernelDesc& desc);
    size_t size() const { return kernels_.size(); }
    // Writes the VkPipelineCache data to path (temp file + rename). No-op for an empty path.
    void save(const std::string& path) const;

private:
    Context* ctx_;
    UniquePipelineCache cache_;
    std::map<KernelDesc, std::unique_ptr<Kernel>> kernels_;
};

}  // namespace engine::vk
