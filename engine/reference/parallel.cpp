#include "engine/reference/parallel.h"

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace engine::reference {
namespace {

std::atomic<int> g_threads{1};

}  // namespace

void set_reference_threads(int threads) { g_threads = std::max(1, threads); }
int reference_threads() { return g_threads; }

void parallel_for(int64_t n, const std::function<void(int64_t, int64_t)>& body) {
    const int64_t threads = std::min<int64_t>(g_threads, n);
    if (threads <= 1) {
        if (n > 0) body(0, n);
        return;
    }
    std::vector<std::thread> pool;
    pool.reserve(static_cast<size_t>(threads - 1));
    const auto chunk = [&](int64_t t) { return n * t / threads; };
    for (int64_t t = 1; t < threads; ++t) pool.emplace_back(body, chunk(t), chunk(t + 1));
    body(0, chunk(1));
    for (std::thread& th : pool) th.join();
}

}  // namespace engine::reference
