#include "engine/ops/half.h"

#include <Eigen/Core>

namespace engine::ops {

std::vector<uint16_t> to_half(const std::vector<float>& v) {
    std::vector<uint16_t> h(v.size());
    for (size_t i = 0; i < v.size(); ++i) h[i] = Eigen::numext::bit_cast<uint16_t>(Eigen::half(v[i]));
    return h;
}

std::vector<float> round_to_half(const std::vector<float>& v) {
    std::vector<float> r(v.size());
    for (size_t i = 0; i < v.size(); ++i) r[i] = static_cast<float>(Eigen::half(v[i]));
    return r;
}

}  // namespace engine::ops
