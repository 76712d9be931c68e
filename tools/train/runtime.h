#pragma once
// Process-wide settings that decide LibTorch's speed on this machine (../shared/notes/libtorch-cpu.md).
#include <cstdint>

namespace sio_train {

// Keeps freed memory in the process (glibc mallopt: no mmap for large blocks, no trimming): fresh large
// allocations cost ~3.7 ms per MB in this VM, and every training step allocates the same ~GB again.
// Sets LibTorch's intra-op threads (0: all cores; this LibTorch otherwise defaults to 1).
void tune_runtime(int64_t threads);

}  // namespace sio_train
