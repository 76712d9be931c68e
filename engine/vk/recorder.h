#pragma once
// Records many dispatches, with the barriers between them, into one command buffer; submits it once with a
// fence; waits on the fence (never vkQueueWaitIdle). A recorded buffer can be submitted again unchanged, which
// is how a session replays the forward pass of each batch. Optional timestamps give per-dispatch device time.
#include "engine/vk/kernel.h"
#include "engine/vk/memory.h"

#include <initializer_list>
#include <span>
#include <string>
#include <vector>

namespace engine::vk {

struct DispatchTiming {
    std::string label;
    double device_ms = 0.0;
};

class Recorder {
public:
    explicit Recorder(Context& ctx, bool timestamps = false, uint32_t max_timestamps = 4096);
    ~Recorder();
    Recorder(const Recorder&) = delete;
    Recorder& operator=(const Recorder&) = delete;

    // Starts a new recording; forgets descriptor sets and views of the previous one. Waits for a pending submit.
    void begin();
    // One dispatch. args bind to the kernel's bindings in order. Unless `independent`, a compute->compute memory
    // barrier is recorded first so that the dispatch sees everything earlier ones wrote.
    void dispatch(const Kernel& k, std::span<const BufferSlice> args, const void* push, size_t push_bytes,
                  std::array<uint32_t, 3> groups, const char* label = nullptr, bool independent = false);
    template <class Push>
    void dispatch(const Kernel& k, std::initializer_list<BufferSlice> args, const Push& push,
                  std::array<uint32_t, 3> groups, const char* label = nullptr, bool independent = false) {
        dispatch(k, std::span<const BufferSlice>(args.begin(), args.size()), &push, sizeof(Push), groups, label,
                 independent);
    }
    void copy(const BufferSlice& src, const BufferSlice& dst);
    void fill(const BufferSlice& dst, uint32_t word);
    // A full barrier (compute and transfer writes visible to compute, transfer and host reads).
    void barrier();
    void end();
    // Submits the recorded buffer (again, if it was submitted before) and returns at once.
    void submit();
    // Waits for the last submit's fence.
    void wait();
    // end() if still recording, submit(), wait().
    void run();

    uint32_t dispatch_count() const { return dispatches_; }
    // After wait(): device time of each labelled dispatch (timestamps must be on and supported).
    std::vector<DispatchTiming> timings() const;
    // After wait(): device time from the first to the last recorded command.
    double device_ms() const;

private:
    VkDescriptorSet allocate_set(VkDescriptorSetLayout layout);
    void emit_barrier();

    Context* ctx_;
    UniqueCommandPool pool_;
    VkCommandBuffer cmd_ = VK_NULL_HANDLE;
    UniqueFence fence_;
    std::vector<UniqueDescriptorPool> descriptor_pools_;
    size_t pool_index_ = 0;
    std::vector<UniqueBufferView> views_;
    UniqueQueryPool queries_;
    uint32_t max_timestamps_ = 0;
    uint32_t timestamp_count_ = 0;
    std::vector<std::string> labels_;
    bool recording_ = false;
    bool pending_ = false;
    bool dirty_ = false;  // a command since the last barrier
    uint32_t dispatches_ = 0;
};

}  // namespace engine::vk
