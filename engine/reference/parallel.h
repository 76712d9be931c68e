#pragma once
// Optional threading of the reference ops over independent outputs (rows, output planes, heads).
// Results never depend on the thread count: every output element is produced by the same sequential loop,
// whichever thread runs it, so a threaded run is bit-identical to a single-threaded one.
#include <cstdint>
#include <functional>

namespace engine::reference {

// Threads the ops may use; 1 (the default) runs everything on the calling thread. Values < 1 mean 1.
// Set it once before running (it is a process-wide setting, not synchronised with running ops).
void set_reference_threads(int threads);
int reference_threads();

// Calls body(begin, end) on disjoint chunks covering [0, n), on up to reference_threads() threads.
void parallel_for(int64_t n, const std::function<void(int64_t begin, int64_t end)>& body);

}  // namespace engine::reference
