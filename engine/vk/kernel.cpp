#include "engine/vk/kernel.h"

#include "shaders/registry.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <tuple>

namespace engine::vk {

bool KernelDesc::operator<(const KernelDesc& o) const {
    return std::tie(shader, bindings, push_bytes, local_size, spec) <
           std::tie(o.shader, o.bindings, o.push_bytes, o.local_size, o.spec);
}

namespace {
VkDescriptorType descriptor_type(Binding b) {
    switch (b) {
        case Binding::Storage: return VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        case Binding::TexelF32x4:
        case Binding::TexelF16x4: return VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
    }
    return VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
}
}  // namespace

Kernel::Kernel(Context& ctx, VkPipelineCache cache, KernelDesc desc) : desc_(std::move(desc)) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::span<const uint32_t> spv = shaders::find(desc_.shader);
    if (spv.empty()) throw Error("no shader variant named '" + desc_.shader + "' is compiled into this binary");
    if (desc_.push_bytes > ctx.info().max_push_constants_bytes)
        throw Error("kernel " + desc_.shader + ": push constants of " + std::to_string(desc_.push_bytes) +
                    " bytes exceed the device limit");
    const VkDevice dev = ctx.device();

    std::vector<VkDescriptorSetLayoutBinding> bindings(desc_.bindings.size());
    for (uint32_t i = 0; i < bindings.size(); ++i) {
        bindings[i].binding = i;
        bindings[i].descriptorType = descriptor_type(desc_.bindings[i]);
        bindings[i].descriptorCount = 1;
        bindings[i].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
    }
    VkDescriptorSetLayoutCreateInfo sli{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    sli.bindingCount = static_cast<uint32_t>(bindings.size());
    sli.pBindings = bindings.data();
    VkDescriptorSetLayout sl = VK_NULL_HANDLE;
    check(vkCreateDescriptorSetLayout(dev, &sli, nullptr, &sl), "vkCreateDescriptorSetLayout");
    set_layout_ = UniqueSetLayout(dev, sl);

    VkPushConstantRange pcr{VK_SHADER_STAGE_COMPUTE_BIT, 0, desc_.push_bytes};
    VkPipelineLayoutCreateInfo pli{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    pli.setLayoutCount = 1;
    pli.pSetLayouts = &sl;
    pli.pushConstantRangeCount = desc_.push_bytes ? 1 : 0;
    pli.pPushConstantRanges = desc_.push_bytes ? &pcr : nullptr;
    VkPipelineLayout pl = VK_NULL_HANDLE;
    check(vkCreatePipelineLayout(dev, &pli, nullptr, &pl), "vkCreatePipelineLayout");
    layout_ = UniquePipelineLayout(dev, pl);

    VkShaderModuleCreateInfo smi{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    smi.codeSize = spv.size() * sizeof(uint32_t);
    smi.pCode = spv.data();
    VkShaderModule sm = VK_NULL_HANDLE;
    check(vkCreateShaderModule(dev, &smi, nullptr, &sm), "vkCreateShaderModule");
    UniqueShaderModule module(dev, sm);

    // Constants 0..2 are the local size; the shader declares local_size_{x,y,z}_id = 0, 1, 2.
    std::vector<uint32_t> values(desc_.local_size.begin(), desc_.local_size.end());
    values.insert(values.end(), desc_.spec.begin(), desc_.spec.end());
    std::vector<VkSpecializationMapEntry> entries(values.size());
    for (uint32_t i = 0; i < entries.size(); ++i) entries[i] = {i, i * 4u, 4u};
    VkSpecializationInfo si{};
    si.mapEntryCount = static_cast<uint32_t>(entries.size());
    si.pMapEntries = entries.data();
    si.dataSize = values.size() * 4;
    si.pData = values.data();

    VkComputePipelineCreateInfo ci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    ci.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
    ci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    ci.stage.module = sm;
    ci.stage.pName = "main";
    ci.stage.pSpecializationInfo = &si;
    ci.layout = pl;
    VkPipeline p = VK_NULL_HANDLE;
    check(vkCreateComputePipelines(dev, cache, 1, &ci, nullptr, &p),
          ("vkCreateComputePipelines(" + desc_.shader + ")").c_str());
    pipeline_ = UniquePipeline(dev, p);
    create_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

KernelCache::KernelCache(Context& ctx, const std::string& persisted_path) : ctx_(&ctx) {
    std::vector<char> data;
    if (!persisted_path.empty()) {
        std::ifstream in(persisted_path, std::ios::binary);
        if (in) data.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    // A cache written by another driver or device is rejected by the driver's header check, never trusted: the
    // header holds the vendor, device and pipelineCacheUUID, and an incompatible blob is ignored.
    VkPipelineCacheCreateInfo ci{VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO};
    ci.initialDataSize = data.size();
    ci.pInitialData = data.empty() ? nullptr : data.data();
    VkPipelineCache c = VK_NULL_HANDLE;
    if (vkCreatePipelineCache(ctx.device(), &ci, nullptr, &c) != VK_SUCCESS) {
        ci.initialDataSize = 0;
        ci.pInitialData = nullptr;
        check(vkCreatePipelineCache(ctx.device(), &ci, nullptr, &c), "vkCreatePipelineCache");
    }
    cache_ = UniquePipelineCache(ctx.device(), c);
}

KernelCache::~KernelCache() = default;

const Kernel& KernelCache::get(const KernelDesc& desc) {
    auto it = kernels_.find(desc);
    if (it != kernels_.end()) return *it->second;
    auto k = std::make_unique<Kernel>(*ctx_, cache_.get(), desc);
    return *kernels_.emplace(desc, std::move(k)).first->second;
}

void KernelCache::save(const std::string& path) const {
    if (path.empty()) return;
    size_t n = 0;
    check(vkGetPipelineCacheData(ctx_->device(), cache_.get(), &n, nullptr), "vkGetPipelineCacheData");
    std::vector<char> data(n);
    if (n) check(vkGetPipelineCacheData(ctx_->device(), cache_.get(), &n, data.data()), "vkGetPipelineCacheData");
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::create_directories(fs::path(path).parent_path(), ec);
    const std::string tmp = path + ".tmp";
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw Error("pipeline cache: cannot write " + tmp);
        out.write(data.data(), static_cast<std::streamsize>(n));
        if (!out) throw Error("pipeline cache: write failed for " + tmp);
    }
    fs::rename(tmp, path, ec);
    if (ec) throw Error("pipeline cache: cannot rename " + tmp + " to " + path + ": " + ec.message());
}

}  // namespace engine::vk
