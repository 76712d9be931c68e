#include "tools/train/runtime.h"

#include <ATen/Parallel.h>
#include <malloc.h>

#include <thread>

namespace sio_train {

void tune_runtime(int64_t threads) {
    mallopt(M_MMAP_MAX, 0);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    mallopt(M_TOP_PAD, 64 << 20);
    const int64_t n = threads > 0 ? threads : static_cast<int64_t>(std::max(1u, std::thread::hardware_concurrency()));
    at::set_num_threads(static_cast<int>(n));
}

}  // namespace sio_train
