#include "engine/vk/recorder.h"

#include <algorithm>

namespace engine::vk {
namespace {
constexpr uint32_t kSetsPerPool = 1024;

UniqueDescriptorPool make_descriptor_pool(VkDevice dev) {
    const VkDescriptorPoolSize sizes[] = {
        {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kSetsPerPool * 6},
        {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, kSetsPerPool * 2},
        {VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, kSetsPerPool * 6},
    };
    VkDescriptorPoolCreateInfo ci{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    ci.maxSets = kSetsPerPool;
    ci.poolSizeCount = 3;
    ci.pPoolSizes = sizes;
    VkDescriptorPool p = VK_NULL_HANDLE;
    check(vkCreateDescriptorPool(dev, &ci, nullptr, &p), "vkCreateDescriptorPool");
    return UniqueDescriptorPool(dev, p);
}
}  // namespace

Recorder::Recorder(Context& ctx, bool timestamps, uint32_t max_timestamps) : ctx_(&ctx) {
    const VkDevice dev = ctx.device();
    VkCommandPoolCreateInfo pi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pi.queueFamilyIndex = ctx.queue_family();
    VkCommandPool pool = VK_NULL_HANDLE;
    check(vkCreateCommandPool(dev, &pi, nullptr, &pool), "vkCreateCommandPool");
    pool_ = UniqueCommandPool(dev, pool);
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = pool;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    check(vkAllocateCommandBuffers(dev, &ai, &cmd_), "vkAllocateCommandBuffers");
    VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    VkFence f = VK_NULL_HANDLE;
    check(vkCreateFence(dev, &fi, nullptr, &f), "vkCreateFence");
    fence_ = UniqueFence(dev, f);
    if (timestamps && ctx.info().timestamps) {
        VkQueryPoolCreateInfo qi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
        qi.queryType = VK_QUERY_TYPE_TIMESTAMP;
        qi.queryCount = max_timestamps;
        VkQueryPool q = VK_NULL_HANDLE;
        check(vkCreateQueryPool(dev, &qi, nullptr, &q), "vkCreateQueryPool");
        queries_ = UniqueQueryPool(dev, q);
        max_timestamps_ = max_timestamps;
    }
}

Recorder::~Recorder() {
    // The command buffer may still execute: wait before its resources go away.
    if (pending_) {
        VkFence f = fence_.get();
        vkWaitForFences(ctx_->device(), 1, &f, VK_TRUE, UINT64_MAX);
    }
}

void Recorder::begin() {
    if (pending_) wait();
    check(vkResetCommandBuffer(cmd_, 0), "vkResetCommandBuffer");
    for (auto& p : descriptor_pools_) check(vkResetDescriptorPool(ctx_->device(), p.get(), 0), "vkResetDescriptorPool");
    pool_index_ = 0;
    views_.clear();
    labels_.clear();
    timestamp_count_ = 0;
    dispatches_ = 0;
    dirty_ = false;
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    check(vkBeginCommandBuffer(cmd_, &bi), "vkBeginCommandBuffer");
    if (queries_) {
        vkCmdResetQueryPool(cmd_, queries_.get(), 0, max_timestamps_);
        vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, queries_.get(), timestamp_count_++);
    }
    // Orders this buffer after everything submitted before it on the queue: sessions replay buffers that share
    // activation memory, so the next batch must not overwrite what the previous one still reads.
    emit_barrier();
    recording_ = true;
}

VkDescriptorSet Recorder::allocate_set(VkDescriptorSetLayout layout) {
    for (;;) {
        if (pool_index_ == descriptor_pools_.size()) descriptor_pools_.push_back(make_descriptor_pool(ctx_->device()));
        VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
        ai.descriptorPool = descriptor_pools_[pool_index_].get();
        ai.descriptorSetCount = 1;
        ai.pSetLayouts = &layout;
        VkDescriptorSet set = VK_NULL_HANDLE;
        const VkResult r = vkAllocateDescriptorSets(ctx_->device(), &ai, &set);
        if (r == VK_SUCCESS) return set;
        if (r != VK_ERROR_OUT_OF_POOL_MEMORY && r != VK_ERROR_FRAGMENTED_POOL) check(r, "vkAllocateDescriptorSets");
        ++pool_index_;
    }
}

void Recorder::emit_barrier() {
    VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
    mb.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT |
                       VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_UNIFORM_READ_BIT;
    vkCmdPipelineBarrier(cmd_, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                         VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &mb, 0, nullptr,
                         0, nullptr);
    dirty_ = false;
}

void Recorder::barrier() {
    if (!recording_) throw Error("Recorder::barrier outside begin()/end()");
    emit_barrier();
}

void Recorder::dispatch(const Kernel& k, std::span<const BufferSlice> args, const void* push, size_t push_bytes,
                        std::array<uint32_t, 3> groups, const char* label, bool independent) {
    if (!recording_) throw Error("Recorder::dispatch outside begin()/end()");
    const KernelDesc& d = k.desc();
    // Contract checks that catch an op/shader mismatch at record time instead of as a device fault.
    if (args.size() != d.bindings.size())
        throw Error("kernel " + d.shader + ": " + std::to_string(args.size()) + " buffers bound, layout has " +
                    std::to_string(d.bindings.size()));
    if (push_bytes != d.push_bytes)
        throw Error("kernel " + d.shader + ": push constants of " + std::to_string(push_bytes) + " bytes, layout has " +
                    std::to_string(d.push_bytes));
    if (groups[0] == 0 || groups[1] == 0 || groups[2] == 0) return;  // nothing to do

    const VkDevice dev = ctx_->device();
    const VkDescriptorSet set = allocate_set(k.set_layout());
    std::vector<VkDescriptorBufferInfo> infos(args.size());
    std::vector<VkBufferView> views(args.size(), VK_NULL_HANDLE);
    std::vector<VkWriteDescriptorSet> writes(args.size());
    for (uint32_t i = 0; i < args.size(); ++i) {
        const BufferSlice& a = args[i];
        if (!a.buffer) throw Error("kernel " + d.shader + ": binding " + std::to_string(i) + " is empty");
        VkWriteDescriptorSet& w = writes[i];
        w.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
        w.dstSet = set;
        w.dstBinding = i;
        w.descriptorCount = 1;
        const Binding b = d.bindings[i];
        if (b == Binding::TexelF32x4 || b == Binding::TexelF16x4) {
            const VkDeviceSize texel = b == Binding::TexelF32x4 ? 16 : 8;
            VkBufferViewCreateInfo vi{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
            vi.buffer = a.buffer->handle();
            vi.format = b == Binding::TexelF32x4 ? VK_FORMAT_R32G32B32A32_SFLOAT : VK_FORMAT_R16G16B16A16_SFLOAT;
            vi.offset = a.offset;
            vi.range = std::min<VkDeviceSize>(a.size / texel, ctx_->info().max_texel_buffer_elements) * texel;
            VkBufferView v = VK_NULL_HANDLE;
            check(vkCreateBufferView(dev, &vi, nullptr, &v), "vkCreateBufferView");
            views_.emplace_back(dev, v);
            views[i] = v;
            w.descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
            w.pTexelBufferView = &views[i];
        } else {
            const VkDeviceSize limit = ctx_->info().max_storage_buffer_range;
            if (a.size > limit)
                throw Error("kernel " + d.shader + ": binding " + std::to_string(i) + " range of " +
                            std::to_string(a.size) + " bytes exceeds the device limit of " + std::to_string(limit));
            infos[i] = {a.buffer->handle(), a.offset, a.size};
            w.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
            w.pBufferInfo = &infos[i];
        }
    }
    vkUpdateDescriptorSets(dev, static_cast<uint32_t>(writes.size()), writes.data(), 0, nullptr);

    if (dirty_ && !independent) emit_barrier();
    vkCmdBindPipeline(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, k.pipeline());
    vkCmdBindDescriptorSets(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, k.layout(), 0, 1, &set, 0, nullptr);
    if (push_bytes)
        vkCmdPushConstants(cmd_, k.layout(), VK_SHADER_STAGE_COMPUTE_BIT, 0, static_cast<uint32_t>(push_bytes), push);
    vkCmdDispatch(cmd_, groups[0], groups[1], groups[2]);
    dirty_ = true;
    ++dispatches_;
    if (queries_ && label && timestamp_count_ < max_timestamps_) {
        vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries_.get(), timestamp_count_++);
        labels_.emplace_back(label);
    }
}

void Recorder::copy(const BufferSlice& src, const BufferSlice& dst) {
    if (!recording_) throw Error("Recorder::copy outside begin()/end()");
    if (src.size > dst.size) throw Error("Recorder::copy: source larger than destination");
    if (dirty_) emit_barrier();
    VkBufferCopy region{src.offset, dst.offset, src.size};
    vkCmdCopyBuffer(cmd_, src.buffer->handle(), dst.buffer->handle(), 1, &region);
    dirty_ = true;
}

void Recorder::fill(const BufferSlice& dst, uint32_t word) {
    if (!recording_) throw Error("Recorder::fill outside begin()/end()");
    if (dirty_) emit_barrier();
    vkCmdFillBuffer(cmd_, dst.buffer->handle(), dst.offset, dst.size, word);
    dirty_ = true;
}

void Recorder::end() {
    if (!recording_) throw Error("Recorder::end without begin()");
    // Make every device write visible to the host once the fence signals (mapped, coherent memory).
    VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
    mb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(cmd_, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                         VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &mb, 0, nullptr, 0, nullptr);
    check(vkEndCommandBuffer(cmd_), "vkEndCommandBuffer");
    recording_ = false;
}

void Recorder::submit() {
    if (recording_) throw Error("Recorder::submit while recording: call end() first");
    if (pending_) wait();
    VkFence f = fence_.get();
    check(vkResetFences(ctx_->device(), 1, &f), "vkResetFences");
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cmd_;
    check(vkQueueSubmit(ctx_->queue(), 1, &si, f), "vkQueueSubmit");
    pending_ = true;
}

void Recorder::wait() {
    if (!pending_) return;
    VkFence f = fence_.get();
    check(vkWaitForFences(ctx_->device(), 1, &f, VK_TRUE, UINT64_MAX), "vkWaitForFences");
    pending_ = false;
}

void Recorder::run() {
    if (recording_) end();
    submit();
    wait();
}

std::vector<DispatchTiming> Recorder::timings() const {
    std::vector<DispatchTiming> out;
    if (!queries_ || timestamp_count_ < 2 || pending_) return out;
    std::vector<uint64_t> t(timestamp_count_);
    check(vkGetQueryPoolResults(ctx_->device(), queries_.get(), 0, timestamp_count_, t.size() * 8, t.data(), 8,
                                VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT),
          "vkGetQueryPoolResults");
    const double ns = ctx_->info().timestamp_period_ns;
    for (uint32_t i = 1; i < timestamp_count_; ++i)
        out.push_back({labels_[i - 1], static_cast<double>(t[i] - t[i - 1]) * ns * 1e-6});
    return out;
}

double Recorder::device_ms() const {
    double s = 0.0;
    for (const auto& d : timings()) s += d.device_ms;
    return s;
}

}  // namespace engine::vk
