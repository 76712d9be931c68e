#pragma once
// Pixel accuracy and IoU per lane class of lane images (the paper's Tables II and III), accumulated over any
// number of images. Each of the 3 channels is a binary problem: a pixel is predicted lane of class k when its
// probability of k reaches PixelOptions::threshold (and, with argmax, k is also its most probable class), and
// is labelled lane of class k when its label is nonzero (uint8) or >= 0.5 (float). See docs/METRICS.md
// "Pixel metrics".
#include <array>
#include <cstdint>
#include <span>

#include "host/eval/map_metrics.h"

namespace host::eval {

// How a 3-channel image is laid out: CHW (planar: channel c at c * W * H + row * W + col, as
// host::mapper::LaneImage) or HWC (interleaved: (row * W + col) * 3 + c, as cv::Mat CV_8UC3).
enum class Layout { kCHW, kHWC };

struct PixelOptions {
    float threshold = 0.5f;  // probability at which a pixel counts as predicted lane
    bool argmax = false;     // also require the class to be the pixel's most probable one (ties: lowest class)
};

struct PixelCounts {
    int64_t tp = 0, fp = 0, fn = 0, tn = 0;
    int64_t pixels() const { return tp + fp + fn + tn; }
    double accuracy_pct() const;    // (tp + tn) / pixels
    double iou() const;             // tp / (tp + fp + fn): the lane pixels' IoU, in [0, 1]
    double lane_ratio_pct() const;  // (tp + fn) / pixels: the share of labelled lane pixels
};

struct PixelMetrics {
    PixelOptions options;
    int64_t images = 0;
    std::array<PixelCounts, kNumClasses> per_class{};
    double accuracy_total_pct = 0.0;    // micro: correct pixel-class decisions / all of them
    double miou_total = 0.0;            // mean of the per-class IoUs (classes without any lane pixel: skipped)
    double lane_ratio_total_pct = 0.0;  // micro: labelled lane pixel-class cells / all of them
};

class PixelAccumulator {
public:
    explicit PixelAccumulator(const PixelOptions& options = {});

    // prob: 3 * width * height probabilities; label: 3 * width * height values. Throws host::eval::Error on
    // a size mismatch, a non-positive size or a non-finite probability.
    void add(std::span<const float> prob, Layout prob_layout, std::span<const uint8_t> label, Layout label_layout,
             int width, int height);
    void add(std::span<const float> prob, Layout prob_layout, std::span<const float> label, Layout label_layout,
             int width, int height);
    // Adds another accumulator's counts (e.g. one per thread); the options must be equal.
    void merge(const PixelAccumulator& other);

    PixelMetrics result() const;
    const PixelOptions& options() const { return options_; }

private:
    template <typename Label>
    void add_impl(std::span<const float> prob, Layout prob_layout, std::span<const Label> label, Layout label_layout,
                  int width, int height);

    PixelOptions options_;
    int64_t images_ = 0;
    std::array<PixelCounts, kNumClasses> counts_{};
};

}  // namespace host::eval
