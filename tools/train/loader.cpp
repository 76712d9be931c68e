#include "tools/train/loader.h"

#include <cstring>

namespace sio_train {

std::vector<int64_t> epoch_order(int64_t n, uint64_t seed, int64_t epoch, bool shuffle) {
    std::vector<int64_t> order(static_cast<size_t>(n));
    for (int64_t i = 0; i < n; ++i) order[static_cast<size_t>(i)] = i;
    if (!shuffle) return order;
    std::mt19937_64 rng = sample_rng(seed, epoch, -1);
    for (int64_t i = n - 1; i > 0; --i) {
        // rng() % (i + 1): a bias below 2^-40 for any dataset size here, and portable (std::shuffle is not).
        const int64_t j = static_cast<int64_t>(rng() % static_cast<uint64_t>(i + 1));
        std::swap(order[static_cast<size_t>(i)], order[static_cast<size_t>(j)]);
    }
    return order;
}

BatchLoader::BatchLoader(const Dataset& dataset, LoaderOptions options)
    : dataset_(dataset), o_(std::move(options)), order_(epoch_order(dataset.size(), o_.seed, o_.epoch, o_.shuffle)) {
    const int64_t n = dataset.size(), b = std::max<int64_t>(1, o_.batch_size);
    batches_ = o_.drop_last ? n / b : (n + b - 1) / b;
    next_claim_ = next_deliver_ = std::clamp<int64_t>(o_.first_batch, 0, batches_);
    for (int64_t t = 0; t < std::max<int64_t>(1, o_.threads); ++t) workers_.emplace_back([this] { work(); });
}

BatchLoader::~BatchLoader() {
    {
        std::lock_guard lock(mutex_);
        stop_ = true;
    }
    changed_.notify_all();
    for (std::thread& t : workers_) t.join();
}

Batch BatchLoader::make(int64_t b) const {
    const int64_t first = b * o_.batch_size, count = std::min(o_.batch_size, dataset_.size() - first);
    Batch batch;
    batch.index = b;
    std::vector<Sample> samples;
    for (int64_t k = 0; k < count; ++k) {
        const int64_t i = order_[static_cast<size_t>(first + k)];
        Sample s = dataset_.load(i, o_.labels);
        if (o_.augment) {
            std::mt19937_64 rng = sample_rng(o_.seed, o_.epoch, i);
            augment(s, o_.augment_options, rng);
        }
        samples.push_back(std::move(s));
    }
    const int64_t size = samples.front().size, r = static_cast<int64_t>(samples.front().coeffs.size());
    const size_t plane = static_cast<size_t>(size * size * 3);
    batch.rgb = torch::empty({count, size, size, 3}, torch::kUInt8);
    batch.coeffs = torch::empty({count, r}, torch::kFloat);
    batch.lane_count = torch::empty({count}, torch::kLong);
    batch.derived = torch::empty({count}, torch::kFloat);
    torch::Tensor lanes = o_.labels ? torch::empty({count, size, size, 3}, torch::kUInt8) : torch::Tensor();
    bool any_ignore = false;
    int64_t ic = 1;  // 3 when any sample has per-class planes; one-plane masks are then repeated per class
    for (const Sample& s : samples) {
        any_ignore = any_ignore || !s.ignore.empty();
        if (s.ignore_channels == 3) ic = 3;
    }
    const size_t pixels = static_cast<size_t>(size * size);
    torch::Tensor ignore = any_ignore ? torch::zeros({count, size, size, ic}, torch::kUInt8) : torch::Tensor();
    for (int64_t k = 0; k < count; ++k) {
        const Sample& s = samples[static_cast<size_t>(k)];
        std::memcpy(batch.rgb.data_ptr<uint8_t>() + static_cast<size_t>(k) * plane, s.rgb.data(), plane);
        std::memcpy(batch.coeffs.data_ptr<float>() + k * r, s.coeffs.data(), sizeof(float) * static_cast<size_t>(r));
        batch.lane_count[k] = s.lane_count;
        batch.derived[k] = s.derived_labels ? 1.0f : 0.0f;
        if (o_.labels) std::memcpy(lanes.data_ptr<uint8_t>() + static_cast<size_t>(k) * plane, s.lanes.data(), plane);
        if (!s.ignore.empty()) {
            uint8_t* dst = ignore.data_ptr<uint8_t>() + static_cast<size_t>(k) * pixels * static_cast<size_t>(ic);
            if (s.ignore_channels == ic)
                std::memcpy(dst, s.ignore.data(), pixels * static_cast<size_t>(ic));
            else
                for (size_t q = 0; q < pixels; ++q)
                    for (int64_t c = 0; c < ic; ++c)
                        dst[q * static_cast<size_t>(ic) + static_cast<size_t>(c)] = s.ignore[q];
        }
        batch.ids.push_back(s.id);
    }
    // NHWC permuted to NCHW is the channels_last layout the model's output has.
    if (o_.labels) batch.lanes = lanes.to(torch::kFloat).permute({0, 3, 1, 2});
    if (any_ignore) batch.ignore = ignore.to(torch::kFloat).permute({0, 3, 1, 2});
    return batch;
}

void BatchLoader::work() {
    for (;;) {
        int64_t b;
        {
            std::unique_lock lock(mutex_);
            changed_.wait(lock, [&] {
                return stop_ || next_claim_ >= batches_ || next_claim_ < next_deliver_ + o_.max_batches_ahead;
            });
            if (stop_ || next_claim_ >= batches_) return;
            b = next_claim_++;
        }
        try {
            Batch batch = make(b);
            std::lock_guard lock(mutex_);
            ready_.emplace(b, std::move(batch));
        } catch (...) {
            std::lock_guard lock(mutex_);
            if (!error_) error_ = std::current_exception();
            stop_ = true;
        }
        changed_.notify_all();
    }
}

std::optional<Batch> BatchLoader::next() {
    std::unique_lock lock(mutex_);
    if (next_deliver_ >= batches_) return std::nullopt;
    changed_.wait(lock, [&] { return error_ || ready_.count(next_deliver_) > 0; });
    if (error_) std::rethrow_exception(error_);
    Batch b = std::move(ready_.at(next_deliver_));
    ready_.erase(next_deliver_++);
    lock.unlock();
    changed_.notify_all();
    return b;
}

}  // namespace sio_train
