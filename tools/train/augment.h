#pragma once
// Augmentations applied identically to a sample's image and label, with the road coefficients transformed
// so that they still describe the road in the new tile (docs/design/training.md, "Augmentation").
#include <cstdint>
#include <random>

#include "tools/train/dataset.h"

namespace sio_train {

struct AugmentOptions {
    bool flips = true;          // horizontal / vertical flips (their product is the 180 degree rotation)
    double scale_prob = 0.5;    // probability of a zoom about the tile centre
    double scale_jitter = 0.1;  // zoom factor in [1 / (1 + j), 1 + j], log-uniform
    double brightness = 0.2;    // colour jitter amplitudes (factors 1 +- amplitude), road pixels only
    double contrast = 0.2;
    double saturation = 0.2;
    double blur_prob = 0.3;         // probability of a Gaussian blur
    double blur_sigma_max = 1.2;    // px; sigma uniform in [0.3, max]
    double label_threshold = 0.25;  // a zoomed label pixel is a lane when its bilinear value is >= this
};

// Deterministic per (seed, epoch, sample index): the same on every run and thread schedule.
std::mt19937_64 sample_rng(uint64_t seed, int64_t epoch, int64_t index);

// Transforms the sample in place. Pixels that are 0 in all channels (the mask) stay 0. Geometric
// transforms are skipped unless the sample has the 3 quadratic coefficients y = c0 + c1 x + c2 x^2.
void augment(Sample& sample, const AugmentOptions& options, std::mt19937_64& rng);

// The coefficient transforms (tile frame: x right, y up, both in half-tile units).
void flip_coeffs_horizontal(float* c);  // x -> -x: (c0, -c1, c2)
void flip_coeffs_vertical(float* c);    // y -> -y: (-c0, -c1, -c2)
void zoom_coeffs(float* c, double s);   // (x, y) -> s (x, y): (s c0, c1, c2 / s)

}  // namespace sio_train
