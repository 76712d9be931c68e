#include "host/tiling/producer.h"

#include <sstream>

namespace host::tiling {

TileBatchProducer::TileBatchProducer(std::size_t num_tiles, PrepareFn prepare, ProducerConfig config)
    : num_tiles_(num_tiles),
      prepare_(std::move(prepare)),
      config_(config),
      num_batches_(config.batch_size == 0 ? 0 : (num_tiles + config.batch_size - 1) / config.batch_size) {
    if (config.batch_size == 0 || config.num_threads < 1 || config.max_batches_ahead == 0) {
        std::ostringstream os;
        os << "tile producer: batch_size, num_threads and max_batches_ahead must be >= 1 (got " << config.batch_size
           << ", " << config.num_threads << ", " << config.max_batches_ahead << ")";
        throw Error(os.str());
    }
    workers_.reserve(static_cast<std::size_t>(config.num_threads));
    for (int i = 0; i < config.num_threads; ++i) workers_.emplace_back([this] { work(); });
}

TileBatchProducer::TileBatchProducer(const TilePreparer& preparer, const std::vector<TileSpec>& specs,
                                     ProducerConfig config)
    : TileBatchProducer(
          specs.size(), [&preparer, &specs](std::size_t i, PreparedTile& out) { preparer.prepare(specs[i], i, out); },
          config) {}

TileBatchProducer::~TileBatchProducer() { stop(); }

void TileBatchProducer::stop() {
    {
        const std::lock_guard lock(mutex_);
        stop_ = true;
    }
    changed_.notify_all();
    for (std::thread& w : workers_) {
        if (w.joinable()) w.join();
    }
}

void TileBatchProducer::work() {
    for (;;) {
        std::size_t b = 0;
        Done d;
        {
            std::unique_lock lock(mutex_);
            // The window: a batch is started only when it is within max_batches_ahead of the consumer.
            changed_.wait(lock, [&] {
                return stop_ || next_claim_ >= num_batches_ || next_claim_ < next_deliver_ + config_.max_batches_ahead;
            });
            if (stop_ || next_claim_ >= num_batches_) return;
            b = next_claim_++;
            if (!spare_.empty()) {
                d.batch = std::move(spare_.back());
                spare_.pop_back();
            }
        }
        d.batch.first_index = b * config_.batch_size;
        const std::size_t end = std::min(num_tiles_, d.batch.first_index + config_.batch_size);
        d.batch.tiles.resize(end - d.batch.first_index);
        try {
            for (std::size_t i = d.batch.first_index; i < end; ++i) {
                {
                    const std::lock_guard lock(mutex_);
                    if (stop_) return;
                }
                prepare_(i, d.batch.tiles[i - d.batch.first_index]);
            }
        } catch (...) { d.error = std::current_exception(); }
        {
            const std::lock_guard lock(mutex_);
            done_.emplace(b, std::move(d));
        }
        changed_.notify_all();
    }
}

void TileBatchProducer::recycle(TileBatch&& batch) {
    const std::lock_guard lock(mutex_);
    if (spare_.size() < config_.max_batches_ahead) spare_.push_back(std::move(batch));
}

std::optional<TileBatch> TileBatchProducer::next() {
    Done d;
    {
        std::unique_lock lock(mutex_);
        changed_.wait(lock, [&] { return stop_ || next_deliver_ >= num_batches_ || done_.count(next_deliver_) > 0; });
        if (stop_ || next_deliver_ >= num_batches_) return std::nullopt;
        auto it = done_.find(next_deliver_);
        d = std::move(it->second);
        done_.erase(it);
        ++next_deliver_;
    }
    changed_.notify_all();  // the window moved: a worker may start the next batch
    if (d.error) std::rethrow_exception(d.error);
    return std::move(d.batch);
}

}  // namespace host::tiling
