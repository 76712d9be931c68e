#pragma once
// Device memory: whole buffers, and an arena that sub-allocates slices of big buffers so that a forward pass
// allocates nothing. On unified-memory devices (lavapipe, most integrated GPUs) buffers are device-local,
// host-visible and coherent and stay mapped: uploads and downloads are memcpy. Elsewhere they go through a
// staging buffer.
#include "engine/vk/context.h"

#include <cstddef>
#include <memory>
#include <vector>

namespace engine::vk {

enum class MemoryUse {
    Device,    // device-local (mapped too when the device has unified memory)
    Staging,   // host-visible, for uploads
    Readback,  // host-visible, cached when possible, for downloads
};

class Buffer {
public:
    Buffer(Context& ctx, VkDeviceSize size_bytes, MemoryUse use = MemoryUse::Device);
    Buffer(Buffer&&) noexcept = default;
    Buffer& operator=(Buffer&&) noexcept = default;
    ~Buffer();

    VkBuffer handle() const { return buffer_.get(); }
    VkDeviceSize size() const { return size_; }
    // The persistent mapping, or nullptr when the memory is not host-visible.
    void* mapped() const { return mapped_; }

private:
    VkDevice device_ = VK_NULL_HANDLE;
    VkDeviceSize size_ = 0;
    UniqueBuffer buffer_;  // creation order; freeing memory_ first is legal (the buffer is never used again)
    UniqueMemory memory_;
    void* mapped_ = nullptr;
};

// A range of a Buffer. Cheap to copy; does not own.
struct BufferSlice {
    const Buffer* buffer = nullptr;
    VkDeviceSize offset = 0;
    VkDeviceSize size = 0;

    // Host pointer to the slice when the buffer is mapped, else nullptr.
    void* host() const;
    float* host_f32() const { return static_cast<float*>(host()); }
    BufferSlice sub(VkDeviceSize byte_offset, VkDeviceSize bytes) const;
    explicit operator bool() const { return buffer != nullptr; }
};

// Bump allocator over device buffers of `chunk_bytes` each (a request larger than a chunk gets its own buffer).
// Slices are aligned to the device's strictest offset alignment and to 64 bytes.
class Arena {
public:
    explicit Arena(Context& ctx, VkDeviceSize chunk_bytes = VkDeviceSize{256} << 20);
    BufferSlice allocate(VkDeviceSize bytes);
    // Forgets every slice; the buffers are kept for reuse.
    void reset();
    VkDeviceSize used_bytes() const { return used_; }
    VkDeviceSize reserved_bytes() const;

private:
    Context* ctx_;
    VkDeviceSize chunk_bytes_;
    VkDeviceSize alignment_;
    // unique_ptr: slices point at their Buffer, which must not move when the list grows.
    std::vector<std::unique_ptr<Buffer>> chunks_;
    size_t current_ = 0;
    VkDeviceSize cursor_ = 0;
    VkDeviceSize used_ = 0;
};

// Host <-> device copies of a slice: memcpy when mapped, else through a staging buffer and a one-off submit.
void upload(Context& ctx, const BufferSlice& dst, const void* src, size_t bytes);
void download(Context& ctx, const BufferSlice& src, void* dst, size_t bytes);

}  // namespace engine::vk
