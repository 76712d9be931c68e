#include "engine/vk/memory.h"

#include <algorithm>
#include <cstring>

namespace engine::vk {
namespace {

constexpr VkBufferUsageFlags kUsage =
    VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT |
    VK_BUFFER_USAGE_STORAGE_TEXEL_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;

VkDeviceSize round_up(VkDeviceSize v, VkDeviceSize a) { return (v + a - 1) / a * a; }

}  // namespace

Buffer::Buffer(Context& ctx, VkDeviceSize size_bytes, MemoryUse use) : device_(ctx.device()), size_(size_bytes) {
    if (size_bytes == 0) throw Error("Buffer: zero-sized buffer requested");
    VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    bi.size = size_bytes;
    bi.usage = kUsage;
    bi.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    VkBuffer b = VK_NULL_HANDLE;
    check(vkCreateBuffer(device_, &bi, nullptr, &b), "vkCreateBuffer");
    buffer_ = UniqueBuffer(device_, b);

    VkMemoryRequirements req{};
    vkGetBufferMemoryRequirements(device_, b, &req);
    VkMemoryPropertyFlags required = 0, preferred = 0;
    switch (use) {
        case MemoryUse::Device:
            required = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
            // Unified memory: take the host-visible device-local type, so that transfers are memcpy.
            preferred = ctx.info().unified_memory
                            ? (VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT)
                            : 0;
            break;
        case MemoryUse::Staging:
            required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
            break;
        case MemoryUse::Readback:
            required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
            preferred = VK_MEMORY_PROPERTY_HOST_CACHED_BIT;
            break;
    }
    const uint32_t type = ctx.memory_type(req.memoryTypeBits, required, preferred);
    VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    ai.allocationSize = req.size;
    ai.memoryTypeIndex = type;
    VkDeviceMemory m = VK_NULL_HANDLE;
    check(vkAllocateMemory(device_, &ai, nullptr, &m), "vkAllocateMemory");
    memory_ = UniqueMemory(device_, m);
    check(vkBindBufferMemory(device_, b, m, 0), "vkBindBufferMemory");
    if (ctx.memory_flags(type) & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT)
        check(vkMapMemory(device_, m, 0, VK_WHOLE_SIZE, 0, &mapped_), "vkMapMemory");
}

Buffer::~Buffer() = default;

void* BufferSlice::host() const {
    if (!buffer || !buffer->mapped()) return nullptr;
    return static_cast<char*>(buffer->mapped()) + offset;
}

BufferSlice BufferSlice::sub(VkDeviceSize byte_offset, VkDeviceSize bytes) const {
    if (byte_offset + bytes > size) throw Error("BufferSlice::sub: range beyond the slice");
    return {buffer, offset + byte_offset, bytes};
}

Arena::Arena(Context& ctx, VkDeviceSize chunk_bytes)
    : ctx_(&ctx),
      chunk_bytes_(std::min<VkDeviceSize>(
          chunk_bytes, ctx.info().max_allocation_bytes ? ctx.info().max_allocation_bytes : chunk_bytes)),
      alignment_(std::max<VkDeviceSize>(ctx.info().min_buffer_alignment, 64)) {}

BufferSlice Arena::allocate(VkDeviceSize bytes) {
    bytes = round_up(std::max<VkDeviceSize>(bytes, 4), alignment_);
    // Try the current chunk, then later (already reserved) chunks, then a new one.
    while (current_ < chunks_.size()) {
        if (cursor_ + bytes <= chunks_[current_]->size()) {
            BufferSlice s{chunks_[current_].get(), cursor_, bytes};
            cursor_ += bytes;
            used_ += bytes;
            return s;
        }
        ++current_;
        cursor_ = 0;
    }
    chunks_.push_back(std::make_unique<Buffer>(*ctx_, std::max(bytes, chunk_bytes_), MemoryUse::Device));
    current_ = chunks_.size() - 1;
    cursor_ = bytes;
    used_ += bytes;
    return {chunks_.back().get(), 0, bytes};
}

void Arena::reset() {
    current_ = 0;
    cursor_ = 0;
    used_ = 0;
}

VkDeviceSize Arena::reserved_bytes() const {
    VkDeviceSize s = 0;
    for (const auto& c : chunks_) s += c->size();
    return s;
}

namespace {

// A one-off copy through a staging buffer, for devices without unified memory.
void staged_copy(Context& ctx, const BufferSlice& dst_or_src, void* host, size_t bytes, bool to_device) {
    Buffer staging(ctx, bytes, to_device ? MemoryUse::Staging : MemoryUse::Readback);
    if (to_device) std::memcpy(staging.mapped(), host, bytes);
    VkCommandPoolCreateInfo pi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pi.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
    pi.queueFamilyIndex = ctx.queue_family();
    VkCommandPool pool = VK_NULL_HANDLE;
    check(vkCreateCommandPool(ctx.device(), &pi, nullptr, &pool), "vkCreateCommandPool");
    UniqueCommandPool pool_owner(ctx.device(), pool);
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = pool;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    check(vkAllocateCommandBuffers(ctx.device(), &ai, &cmd), "vkAllocateCommandBuffers");
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    check(vkBeginCommandBuffer(cmd, &bi), "vkBeginCommandBuffer");
    VkBufferCopy region{};
    region.size = bytes;
    if (to_device) {
        region.dstOffset = dst_or_src.offset;
        vkCmdCopyBuffer(cmd, staging.handle(), dst_or_src.buffer->handle(), 1, &region);
    } else {
        region.srcOffset = dst_or_src.offset;
        vkCmdCopyBuffer(cmd, dst_or_src.buffer->handle(), staging.handle(), 1, &region);
    }
    VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    mb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    mb.dstAccessMask = VK_ACCESS_HOST_READ_BIT | VK_ACCESS_SHADER_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT,
                         VK_PIPELINE_STAGE_HOST_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &mb, 0, nullptr, 0,
                         nullptr);
    check(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");
    VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    VkFence fence = VK_NULL_HANDLE;
    check(vkCreateFence(ctx.device(), &fi, nullptr, &fence), "vkCreateFence");
    UniqueFence fence_owner(ctx.device(), fence);
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cmd;
    check(vkQueueSubmit(ctx.queue(), 1, &si, fence), "vkQueueSubmit");
    check(vkWaitForFences(ctx.device(), 1, &fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
    if (!to_device) std::memcpy(host, staging.mapped(), bytes);
}

void check_range(const BufferSlice& s, size_t bytes, const char* what) {
    if (!s.buffer) throw Error(std::string(what) + ": empty slice");
    if (bytes > s.size)
        throw Error(std::string(what) + ": " + std::to_string(bytes) + " bytes do not fit a slice of " +
                    std::to_string(s.size));
}

}  // namespace

void upload(Context& ctx, const BufferSlice& dst, const void* src, size_t bytes) {
    check_range(dst, bytes, "upload");
    if (void* p = dst.host())
        std::memcpy(p, src, bytes);
    else
        staged_copy(ctx, dst, const_cast<void*>(src), bytes, true);
}

void download(Context& ctx, const BufferSlice& src, void* dst, size_t bytes) {
    check_range(src, bytes, "download");
    if (const void* p = src.host())
        std::memcpy(dst, p, bytes);
    else
        staged_copy(ctx, src, dst, bytes, false);
}

}  // namespace engine::vk
