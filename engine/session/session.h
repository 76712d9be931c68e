#pragma once
// An inference session: N tiles (uint8 RGB + 3 road coefficients each) in, N lane images (3 x H x W sigmoid
// probabilities) out. Construction uploads the weights and plans every activation for max_batch tiles; a batch
// allocates nothing. Two input/output slots let the next batch's upload overlap the current batch's run.
#include "engine/model/forward.h"
#include "engine/model/weights.h"
#include "engine/ops/variant.h"
#include "engine/vk/recorder.h"

#include <deque>
#include <map>
#include <memory>
#include <span>
#include <vector>

namespace engine::session {

class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

struct SessionOptions {
    uint32_t max_batch = 8;
    ops::Variant variant = ops::Variant::Auto;
    bool timestamps = false;  // per-layer device times in timings()
    // Every GEMM weight stored as fp16, arithmetic in fp32: the fp16 storage path for GPUs (half the weight
    // memory). Needs the GPU kernel family; on lavapipe it is correct but slower, and refused under Auto.
    bool half_weights = false;
};

struct LayerTime {
    std::string layer;
    double device_ms = 0.0;
};

class Network;  // the recorded graph (network.h)

class Session {
public:
    Session(vk::Context& ctx, const model::Weights& weights, const SessionOptions& options = {});
    ~Session();
    Session(const Session&) = delete;
    Session& operator=(const Session&) = delete;

    // Uploads the batch into a free slot and submits its forward pass; returns at once. At most two batches are
    // in flight; a third submit waits for the oldest.
    void submit(const model::TileBatch& tiles);
    // Waits for the oldest submitted batch and copies its output (count x C x H x W floats) into out.
    void collect(std::span<float> out);
    // submit + collect.
    void run(const model::TileBatch& tiles, std::span<float> out);

    const model::SioNetConfig& config() const;
    uint32_t max_batch() const { return options_.max_batch; }
    size_t output_floats(uint32_t tiles) const;
    // Device memory held by the session: weights, activations (for max_batch), per-slot inputs and outputs.
    uint64_t weight_bytes() const;
    uint64_t activation_bytes() const;
    double flops_per_tile() const;
    ops::Variant variant() const;
    // Per-layer device time of the last collected batch (timestamps on).
    std::vector<LayerTime> timings() const { return last_timings_; }

private:
    struct Slot;
    vk::Recorder& recorder_for(Slot& slot, uint32_t tiles);

    vk::Context& ctx_;
    SessionOptions options_;
    std::unique_ptr<Network> net_;
    std::vector<std::unique_ptr<Slot>> slots_;
    std::deque<Slot*> pending_;
    size_t next_slot_ = 0;
    std::vector<LayerTime> last_timings_;
};

}  // namespace engine::session
