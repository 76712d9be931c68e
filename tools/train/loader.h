#pragma once
// Batches of decoded, augmented samples, produced by worker threads ahead of the training step and
// delivered in a fixed order (the same batches for the same seed and epoch, whatever the thread timing).
#include <torch/torch.h>

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "tools/train/augment.h"
#include "tools/train/dataset.h"

namespace sio_train {

struct LoaderOptions {
    int64_t batch_size = 16;
    int64_t threads = 1;            // decoding + augmentation workers (LibTorch keeps the cores busy with the step)
    int64_t max_batches_ahead = 4;  // bounds memory however slow the consumer is
    bool shuffle = true;            // permutation of the epoch from (seed, epoch)
    bool augment = false;
    AugmentOptions augment_options;
    bool labels = true;
    bool drop_last = false;  // drop a last, partial batch
    uint64_t seed = 1;
    int64_t epoch = 0;
    int64_t first_batch = 0;  // resume inside an epoch
};

struct Batch {
    int64_t index = 0;
    torch::Tensor rgb;    // uint8 [B, H, W, 3]
    torch::Tensor lanes;  // float [B, 3, H, W] (channels_last), 0/1; undefined without labels
    torch::Tensor
        ignore;  // float [B, 1 or 3, H, W] (channels_last), 1 = not scored (3: per class); undefined when no sample has a mask
    torch::Tensor coeffs;      // float [B, R]
    torch::Tensor lane_count;  // int64 [B], -1 when the sidecar has none
    torch::Tensor derived;     // float [B], 1 where the label is "derived" (the sidecar's label_source), else 0
    std::vector<std::string> ids;
};

// The epoch's sample order: a Fisher-Yates permutation from (seed, epoch), or 0..n-1.
std::vector<int64_t> epoch_order(int64_t n, uint64_t seed, int64_t epoch, bool shuffle);

class BatchLoader {
public:
    BatchLoader(const Dataset& dataset, LoaderOptions options);
    ~BatchLoader();
    BatchLoader(const BatchLoader&) = delete;
    BatchLoader& operator=(const BatchLoader&) = delete;

    int64_t batches() const { return batches_; }
    // The next batch in order; nullopt at the end. Rethrows a worker's exception.
    std::optional<Batch> next();

private:
    void work();
    Batch make(int64_t b) const;

    const Dataset& dataset_;
    LoaderOptions o_;
    std::vector<int64_t> order_;
    int64_t batches_ = 0;

    std::mutex mutex_;
    std::condition_variable changed_;
    std::map<int64_t, Batch> ready_;
    int64_t next_claim_ = 0, next_deliver_ = 0;
    bool stop_ = false;
    std::exception_ptr error_;
    std::vector<std::thread> workers_;
};

}  // namespace sio_train
