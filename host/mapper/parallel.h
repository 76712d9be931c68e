#pragma once
// Internal: the few fork-join helpers the mapper needs. Work runs on a process-wide pool of parked threads
// (parallel.cpp): a DBSCAN call has ~8 parallel steps, and starting std::threads for each (~20-50 us apiece on
// the project's VMs) cost more than two threads saved below ~30k points; a parked worker is woken in a few us.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <type_traits>
#include <vector>

namespace host::mapper::detail {

// Runs call(ctx, t) for t = 1 .. threads - 1 on pool workers while the caller runs call(ctx, 0); returns when all
// are done. Returns false (and runs nothing) when another thread is using the pool.
bool run_on_pool(int threads, void (*call)(void*, int), void* ctx);

// Runs fn(thread_index) on `threads` threads, the calling thread being index 0, and waits for all of them. The
// calls run concurrently (fn may synchronize them with a barrier).
template <class F>
void run_on_threads(int threads, F&& fn) {
    if (threads <= 1) {
        fn(0);
        return;
    }
    auto call = [](void* ctx, int t) { (*static_cast<std::remove_reference_t<F>*>(ctx))(t); };
    if (run_on_pool(threads, call, const_cast<void*>(static_cast<const void*>(&fn)))) return;
    // The pool is busy (concurrent mapper calls): plain threads.
    std::vector<std::thread> pool;
    pool.reserve(static_cast<size_t>(threads - 1));
    for (int t = 1; t < threads; ++t) pool.emplace_back([&fn, t] { fn(t); });
    fn(0);
    for (std::thread& th : pool) th.join();
}

// Calls fn(begin, end) over [0, n) in blocks of `block` items, handed out dynamically so that uneven blocks
// (dense and sparse parts of a map) balance across threads.
template <class F>
void parallel_blocks(int threads, size_t n, size_t block, F&& fn) {
    block = std::max<size_t>(block, 1);
    if (threads <= 1 || n <= block) {
        if (n > 0) fn(size_t{0}, n);
        return;
    }
    std::atomic<size_t> next{0};
    run_on_threads(threads, [&](int) {
        for (;;) {
            const size_t b = next.fetch_add(block, std::memory_order_relaxed);
            if (b >= n) break;
            fn(b, std::min(n, b + block));
        }
    });
}

}  // namespace host::mapper::detail
