#pragma once
// A tiny synthetic dataset in the training format (dataset.h) for smoke runs and tests: a curved road
// (the quadratic of the coefficients) on a noisy background, masked outside the road, with white solid
// edge lines, white broken and yellow lane lines drawn on the image (2-3 px, noisy colour) and, 1 px wide,
// on the label.
#include <cstdint>
#include <string>

namespace sio_train {

// Writes <root>/<split>/<id>.{rgb.png,lanes.png,json} for `count` samples of size x size.
void make_synthetic(const std::string& root, const std::string& split, int64_t count, int64_t size, uint64_t seed);

}  // namespace sio_train
