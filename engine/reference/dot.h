#pragma once
// Double-precision dot product of fp32 vectors with eight independent partial sums in a fixed order:
// the same result on every run and thread count, but without one long dependency chain of additions
// (which would leave the reference ~8x slower on the paper-sized layers).
#include <cstdint>

namespace engine::reference {

inline double dot_double(const float* a, const float* b, int64_t n) {
    double s[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    int64_t i = 0;
    for (; i + 8 <= n; i += 8) {
        for (int k = 0; k < 8; ++k) s[k] += static_cast<double>(a[i + k]) * b[i + k];
    }
    for (; i < n; ++i) s[i % 8] += static_cast<double>(a[i]) * b[i];
    return ((s[0] + s[4]) + (s[1] + s[5])) + ((s[2] + s[6]) + (s[3] + s[7]));
}

}  // namespace engine::reference
