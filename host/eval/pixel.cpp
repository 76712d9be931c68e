// Confusion counts of lane pixels per class (docs/METRICS.md "Pixel metrics").
#include "host/eval/pixel.h"

#include <cmath>
#include <limits>
#include <string>

#include "host/eval/error.h"

namespace host::eval {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double ratio(int64_t num, int64_t den) { return den > 0 ? static_cast<double>(num) / static_cast<double>(den) : kNaN; }

size_t at(Layout layout, size_t pixel, size_t channel, size_t pixels) {
    return layout == Layout::kCHW ? channel * pixels + pixel : pixel * kNumClasses + channel;
}

bool is_lane(uint8_t v) { return v != 0; }
bool is_lane(float v) { return v >= 0.5f; }

}  // namespace

double PixelCounts::accuracy_pct() const { return 100.0 * ratio(tp + tn, pixels()); }
double PixelCounts::iou() const { return ratio(tp, tp + fp + fn); }
double PixelCounts::lane_ratio_pct() const { return 100.0 * ratio(tp + fn, pixels()); }

PixelAccumulator::PixelAccumulator(const PixelOptions& options) : options_(options) {
    if (!std::isfinite(options.threshold)) throw Error("host::eval::PixelAccumulator: threshold must be finite");
}

void PixelAccumulator::add(std::span<const float> prob, Layout prob_layout, std::span<const uint8_t> label,
                           Layout label_layout, int width, int height) {
    add_impl(prob, prob_layout, label, label_layout, width, height);
}

void PixelAccumulator::add(std::span<const float> prob, Layout prob_layout, std::span<const float> label,
                           Layout label_layout, int width, int height) {
    add_impl(prob, prob_layout, label, label_layout, width, height);
}

template <typename Label>
void PixelAccumulator::add_impl(std::span<const float> prob, Layout prob_layout, std::span<const Label> label,
                                Layout label_layout, int width, int height) {
    if (width <= 0 || height <= 0)
        throw Error("host::eval::PixelAccumulator::add: image size " + std::to_string(width) + "x" +
                    std::to_string(height) + " is not positive");
    const size_t pixels = static_cast<size_t>(width) * static_cast<size_t>(height);
    const size_t want = pixels * kNumClasses;
    if (prob.size() != want || label.size() != want)
        throw Error("host::eval::PixelAccumulator::add: " + std::to_string(width) + "x" + std::to_string(height) +
                    "x3 needs " + std::to_string(want) + " values, got " + std::to_string(prob.size()) +
                    " probabilities and " + std::to_string(label.size()) + " labels");
    for (float p : prob)
        if (!std::isfinite(p)) throw Error("host::eval::PixelAccumulator::add: a probability is not finite");

    std::array<PixelCounts, kNumClasses> c{};
    for (size_t px = 0; px < pixels; ++px) {
        std::array<float, kNumClasses> p{};
        size_t best = 0;
        for (size_t k = 0; k < kNumClasses; ++k) {
            p[k] = prob[at(prob_layout, px, k, pixels)];
            if (p[k] > p[best]) best = k;
        }
        for (size_t k = 0; k < kNumClasses; ++k) {
            const bool predicted = p[k] >= options_.threshold && (!options_.argmax || k == best);
            const bool labelled = is_lane(label[at(label_layout, px, k, pixels)]);
            (predicted ? (labelled ? c[k].tp : c[k].fp) : (labelled ? c[k].fn : c[k].tn)) += 1;
        }
    }
    for (size_t k = 0; k < kNumClasses; ++k) {
        counts_[k].tp += c[k].tp;
        counts_[k].fp += c[k].fp;
        counts_[k].fn += c[k].fn;
        counts_[k].tn += c[k].tn;
    }
    ++images_;
}

void PixelAccumulator::merge(const PixelAccumulator& other) {
    if (other.options_.threshold != options_.threshold || other.options_.argmax != options_.argmax)
        throw Error("host::eval::PixelAccumulator::merge: the accumulators have different options");
    for (size_t k = 0; k < kNumClasses; ++k) {
        counts_[k].tp += other.counts_[k].tp;
        counts_[k].fp += other.counts_[k].fp;
        counts_[k].fn += other.counts_[k].fn;
        counts_[k].tn += other.counts_[k].tn;
    }
    images_ += other.images_;
}

PixelMetrics PixelAccumulator::result() const {
    PixelMetrics m;
    m.options = options_;
    m.images = images_;
    m.per_class = counts_;
    PixelCounts sum;
    double iou_sum = 0.0;
    int iou_classes = 0;
    for (const PixelCounts& c : counts_) {
        sum.tp += c.tp;
        sum.fp += c.fp;
        sum.fn += c.fn;
        sum.tn += c.tn;
        if (const double iou = c.iou(); !std::isnan(iou)) {
            iou_sum += iou;
            ++iou_classes;
        }
    }
    m.accuracy_total_pct = sum.accuracy_pct();
    m.lane_ratio_total_pct = sum.lane_ratio_pct();
    m.miou_total = iou_classes > 0 ? iou_sum / iou_classes : kNaN;
    return m;
}

}  // namespace host::eval
