#pragma once
// Prepares tiles on worker threads and hands them out in batches, in tile order, through a bounded window, so
// that the engine's session always has the next batch ready. See docs/design/inputs-osm-tiling.md "Producer".
#include "host/tiling/raster.h"

#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

namespace host::tiling {

struct ProducerConfig {
    std::size_t batch_size = 16;
    int num_threads = 2;
    // Batches prepared ahead of the consumer (in flight or waiting): bounds memory to
    // max_batches_ahead x batch_size tiles (256 KiB each) however slow the consumer is.
    std::size_t max_batches_ahead = 4;
};

struct TileBatch {
    std::size_t first_index = 0;  // tiles are first_index, first_index + 1, ...
    std::vector<PreparedTile> tiles;
};

// OpenCV splits each warpAffine over its own thread pool (TBB in Debian's build); with several workers here,
// call cv::setNumThreads(1) once in the program (tools/) so the two pools do not oversubscribe the cores.
class TileBatchProducer {
public:
    // Prepares tile i with prepare(i, out) for i in [0, num_tiles); `out` may hold buffers of a recycled tile to
    // reuse. prepare must be thread-safe. Batch k holds tiles [k * batch_size, min((k + 1) * batch_size,
    // num_tiles)). Workers start at once.
    using PrepareFn = std::function<void(std::size_t tile_index, PreparedTile& out)>;
    TileBatchProducer(std::size_t num_tiles, PrepareFn prepare, ProducerConfig config = {});
    // Convenience: the tiles of `specs` prepared by `preparer` (both must outlive the producer).
    TileBatchProducer(const TilePreparer& preparer, const std::vector<TileSpec>& specs, ProducerConfig config = {});
    ~TileBatchProducer();
    TileBatchProducer(const TileBatchProducer&) = delete;
    TileBatchProducer& operator=(const TileBatchProducer&) = delete;

    // The next batch in order; blocks until it is ready. nullopt after the last batch or after stop().
    // Rethrows an exception thrown by prepare for a tile of this batch (later batches can still be taken).
    std::optional<TileBatch> next();
    // Gives a consumed batch back so that later batches reuse its buffers instead of allocating (optional; the
    // caller must hold no other reference to its images).
    void recycle(TileBatch&& batch);
    // Asks the workers to finish their current tile and exit, and joins them. Idempotent.
    void stop();

    std::size_t num_batches() const { return num_batches_; }

private:
    struct Done {
        TileBatch batch;
        std::exception_ptr error;
    };
    void work();

    const std::size_t num_tiles_;
    const PrepareFn prepare_;
    const ProducerConfig config_;
    const std::size_t num_batches_;

    std::mutex mutex_;
    std::condition_variable changed_;
    bool stop_ = false;
    std::size_t next_claim_ = 0;    // the next batch a worker starts
    std::size_t next_deliver_ = 0;  // the next batch next() returns
    std::map<std::size_t, Done> done_;
    std::vector<TileBatch> spare_;      // recycled batches, at most max_batches_ahead
    std::vector<std::thread> workers_;  // last: started after every other member exists
};

}  // namespace host::tiling
