#include "tools/train/metrics.h"

#include <cmath>

#include "tools/train/loss.h"
#include "tools/train/model.h"

namespace sio_train {
namespace {

double ratio(int64_t num, int64_t den) { return den == 0 ? 1.0 : static_cast<double>(num) / static_cast<double>(den); }

// Chebyshev dilation by r pixels of a 0/1 [N, C, H, W] tensor.
torch::Tensor dilate(const torch::Tensor& x, int64_t r) {
    if (r == 0) return x;
    return torch::max_pool2d(x, {2 * r + 1, 2 * r + 1}, {1, 1}, {r, r});
}

}  // namespace

Metrics::Metrics(int64_t classes, int64_t tolerance_px, double threshold)
    : counts_(static_cast<size_t>(classes)), tolerance_px_(tolerance_px), threshold_(threshold) {
    if (tolerance_px < 0) throw Error("metrics: tolerance_px must be >= 0");
    if (!(threshold > 0.0 && threshold < 1.0)) throw Error("metrics: threshold must lie in (0, 1)");
}

void Metrics::add(const torch::Tensor& logits, const torch::Tensor& target, const torch::Tensor& ignore) {
    torch::NoGradGuard no_grad;
    const int64_t classes = static_cast<int64_t>(counts_.size());
    if (logits.size(1) != classes || target.sizes() != logits.sizes()) throw Error("metrics: shape mismatch");
    if (ignore.defined()) check_ignore_mask(ignore, logits, "metrics");
    const double logit_threshold = std::log(threshold_ / (1.0 - threshold_));
    torch::Tensor pred = (logits > logit_threshold).to(torch::kFloat), label = (target > 0.5).to(torch::kFloat);
    int64_t plane = logits.size(0) * logits.size(2) * logits.size(3);
    pixels_ += plane;
    if (ignore.defined()) {
        // Ignored pixels are neither predicted nor labelled, and not counted among the negatives either.
        const torch::Tensor keep = (ignore < 0.5).to(torch::kFloat);
        pred = pred * keep;
        label = label * keep;
        const int64_t ignored = plane - keep.sum().item<int64_t>();
        ignored_ += ignored;
        plane -= ignored;
    }
    const torch::Tensor near_label = dilate(label, tolerance_px_), near_pred = dilate(pred, tolerance_px_);
    const auto per_class = [](const torch::Tensor& x) { return x.sum({0, 2, 3}).to(torch::kLong).contiguous(); };
    const torch::Tensor tp = per_class(pred * label), p = per_class(pred), l = per_class(label);
    const torch::Tensor tol_tp = per_class(pred * near_label), tol_fn = per_class(label * (1 - near_pred));
    for (int64_t c = 0; c < classes; ++c) {
        ClassCounts& k = counts_[static_cast<size_t>(c)];
        const int64_t tpc = tp[c].item<int64_t>(), pc = p[c].item<int64_t>(), lc = l[c].item<int64_t>();
        k.tp += tpc;
        k.fp += pc - tpc;
        k.fn += lc - tpc;
        k.tn += plane - pc - lc + tpc;
        k.tol_tp += tol_tp[c].item<int64_t>();
        k.tol_fp += pc - tol_tp[c].item<int64_t>();
        k.tol_fn += tol_fn[c].item<int64_t>();
    }
}

double Metrics::pixel_accuracy(int64_t c) const {
    const ClassCounts& k = counts_.at(static_cast<size_t>(c));
    return ratio(k.tp + k.tn, k.tp + k.tn + k.fp + k.fn);
}
double Metrics::iou(int64_t c) const {
    const ClassCounts& k = counts_.at(static_cast<size_t>(c));
    return ratio(k.tp, k.tp + k.fp + k.fn);
}
double Metrics::tolerant_iou(int64_t c) const {
    const ClassCounts& k = counts_.at(static_cast<size_t>(c));
    return ratio(k.tol_tp, k.tol_tp + k.tol_fp + k.tol_fn);
}
double Metrics::pixel_accuracy_mean() const {
    double s = 0;
    for (size_t c = 0; c < counts_.size(); ++c) s += pixel_accuracy(static_cast<int64_t>(c));
    return s / static_cast<double>(counts_.size());
}
double Metrics::miou() const {
    double s = 0;
    for (size_t c = 0; c < counts_.size(); ++c) s += iou(static_cast<int64_t>(c));
    return s / static_cast<double>(counts_.size());
}
double Metrics::tolerant_miou() const {
    double s = 0;
    for (size_t c = 0; c < counts_.size(); ++c) s += tolerant_iou(static_cast<int64_t>(c));
    return s / static_cast<double>(counts_.size());
}
double Metrics::ignored_fraction() const { return pixels_ == 0 ? 0.0 : static_cast<double>(ignored_) / static_cast<double>(pixels_); }
double Metrics::positive_fraction() const {
    int64_t pos = 0, all = 0;
    for (const ClassCounts& k : counts_) {
        pos += k.tp + k.fn;
        all += k.tp + k.fn + k.fp + k.tn;
    }
    return ratio(pos, all);
}

}  // namespace sio_train
