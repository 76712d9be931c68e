#pragma once
// fp16 storage for the GPU path (GemmOptions::half): weights rounded to the nearest fp16 (ties to even, as
// Eigen::half and every GPU's conversion do), and back.
#include <cstdint>
#include <vector>

namespace engine::ops {

std::vector<uint16_t> to_half(const std::vector<float>& v);
// Each value rounded to fp16 and widened again: what a kernel reading fp16 storage computes with.
std::vector<float> round_to_half(const std::vector<float>& v);

}  // namespace engine::ops
