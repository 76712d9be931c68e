#include "host/mapper/buffer.h"

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace host::mapper::detail {
namespace {
constexpr size_t kHuge = size_t{2} << 20;
constexpr size_t kSmallAlign = 64;
}  // namespace

void* allocate_scratch(size_t bytes, size_t& reserved_bytes) {
    if (bytes == 0) {
        reserved_bytes = 0;
        return nullptr;
    }
    if (bytes < kHuge / 2) {
        reserved_bytes = bytes;
        return ::operator new (bytes, std::align_val_t{kSmallAlign});
    }
    reserved_bytes = (bytes + kHuge - 1) / kHuge * kHuge;
    void* p = ::operator new (reserved_bytes, std::align_val_t{kHuge});
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    madvise(p, reserved_bytes, MADV_HUGEPAGE);  // advice only: failure leaves ordinary pages
#endif
    return p;
}

void free_scratch(void* p, size_t reserved_bytes) noexcept {
    if (!p) return;
    ::operator delete (p, std::align_val_t{reserved_bytes < kHuge / 2 ? kSmallAlign : kHuge});
}

}  // namespace host::mapper::detail
