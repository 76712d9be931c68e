#pragma once
// The score's large tables on transparent huge pages. A 300 km region's score reads and writes tables of hundreds
// of MB at scattered places (28 M node pairs bucketed by node, each node's candidates): on 4 KiB pages nearly every
// such access also misses the TLB (its ~1.5 k entries reach 6 MiB), and each page's first touch is a fault of its
// own, so these steps cost more per pair the larger the region. The kernel here backs memory with 2 MiB pages
// only where asked (transparent_hugepage "madvise", Debian's default), so the tables ask. Advice only: where it
// is refused (another kernel policy, another OS) nothing changes but the speed. docs/BENCHMARKS.md "The cost
// curve on a county of towns".
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace host::eval::detail {

// Asks for huge pages over the whole 2 MiB pages inside [data, data + bytes) not yet touched (those touched keep
// their small pages). Tables under 8 MiB stay as they are: their TLB reach is no problem.
inline void advise_huge_pages(const void* data, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
    if (bytes < 4 * kHuge) return;
    const auto p = reinterpret_cast<std::uintptr_t>(data);
    const std::uintptr_t lo = (p + kHuge - 1) & ~(kHuge - 1), hi = (p + bytes) & ~(kHuge - 1);
    if (hi > lo) (void)madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
#else
    (void)data, (void)bytes;
#endif
}

// v.reserve(n) with its new storage advised before anything is written to it.
template <class T>
void reserve_on_huge_pages(std::vector<T>& v, std::size_t n) {
    if (n <= v.capacity()) return;
    std::vector<T> bigger;
    bigger.reserve(n);
    advise_huge_pages(bigger.data(), bigger.capacity() * sizeof(T));
    bigger.insert(bigger.end(), v.begin(), v.end());
    v.swap(bigger);
}

// v resized to n copies of value, on huge pages where it is large.
template <class T>
void assign_on_huge_pages(std::vector<T>& v, std::size_t n, const T& value) {
    std::vector<T>().swap(v);
    reserve_on_huge_pages(v, n);
    v.assign(n, value);
}

// push_back that grows v (by doubling) into advised storage.
template <class T>
void push_back_on_huge_pages(std::vector<T>& v, const T& value) {
    if (v.size() == v.capacity()) reserve_on_huge_pages(v, std::max<std::size_t>(4096, 2 * v.capacity()));
    v.push_back(value);
}

}  // namespace host::eval::detail
