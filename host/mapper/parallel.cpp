#include "host/mapper/parallel.h"

#include <memory>
#include <mutex>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace host::mapper::detail {
namespace {

inline void cpu_relax() {
#if defined(__SSE2__)
    _mm_pause();
#endif
}

// Workers park on an atomic generation counter: after a job they spin a little (the next step of the same call
// usually follows within microseconds), then sleep in atomic::wait (a futex).
class WorkerPool {
public:
    ~WorkerPool() {
        stop_.store(true, std::memory_order_release);
        for (auto& w : workers_) {
            w->go.fetch_add(1, std::memory_order_release);
            w->go.notify_one();
        }
        for (auto& w : workers_) w->thread.join();
    }

    bool run(int threads, void (*call)(void*, int), void* ctx) {
        std::unique_lock<std::mutex> lock(busy_, std::try_to_lock);
        if (!lock.owns_lock()) return false;
        while (workers_.size() + 1 < static_cast<size_t>(threads)) {
            auto w = std::make_unique<Worker>();
            Worker* raw = w.get();
            const int index = static_cast<int>(workers_.size()) + 1;
            w->thread = std::thread([this, raw, index] { loop(*raw, index); });
            workers_.push_back(std::move(w));
        }
        call_ = call;
        ctx_ = ctx;
        remaining_.store(threads - 1, std::memory_order_relaxed);
        for (int t = 1; t < threads; ++t) {
            workers_[static_cast<size_t>(t - 1)]->go.fetch_add(1, std::memory_order_release);
            workers_[static_cast<size_t>(t - 1)]->go.notify_one();
        }
        call(ctx, 0);
        for (int spin = 0; spin < kSpins && remaining_.load(std::memory_order_acquire) != 0; ++spin) cpu_relax();
        for (int r; (r = remaining_.load(std::memory_order_acquire)) != 0;)
            remaining_.wait(r, std::memory_order_acquire);
        return true;
    }

private:
    static constexpr int kSpins = 4000;  // ~0.1 ms of pause instructions
    struct Worker {
        std::thread thread;
        std::atomic<uint32_t> go{0};
    };

    void loop(Worker& w, int index) {
        uint32_t seen = 0;
        for (;;) {
            uint32_t g = w.go.load(std::memory_order_acquire);
            for (int spin = 0; spin < kSpins && g == seen; ++spin) {
                cpu_relax();
                g = w.go.load(std::memory_order_acquire);
            }
            while (g == seen) {
                w.go.wait(seen, std::memory_order_acquire);
                g = w.go.load(std::memory_order_acquire);
            }
            seen = g;
            if (stop_.load(std::memory_order_acquire)) return;
            call_(ctx_, index);
            if (remaining_.fetch_sub(1, std::memory_order_acq_rel) == 1) remaining_.notify_one();
        }
    }

    std::mutex busy_;
    std::vector<std::unique_ptr<Worker>> workers_;
    void (*call_)(void*, int) = nullptr;
    void* ctx_ = nullptr;
    std::atomic<int> remaining_{0};
    std::atomic<bool> stop_{false};
};

}  // namespace

bool run_on_pool(int threads, void (*call)(void*, int), void* ctx) {
    static WorkerPool pool;
    return pool.run(threads, call, ctx);
}

}  // namespace host::mapper::detail
