#pragma once
// Internal: the few fork-join helpers the mapper needs. Plain std::thread, no pool: the kernels run a handful of
// phases per call, and a thread start (~20 us) is small against the work of a call that is given 2 threads.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace host::mapper::detail {

// Runs fn(thread_index) on `threads` threads, the calling thread being index 0, and waits for all of them.
template <class F>
void run_on_threads(int threads, F&& fn) {
    if (threads <= 1) {
        fn(0);
        return;
    }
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
