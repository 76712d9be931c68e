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
    const int64_t plane = logits.size(0) * logits.size(2) * logits.size(3);
    pixels_ += plane * classes;
    std::vector<int64_t> scored(static_cast<size_t>(classes), plane);  // per class: pixels neither ignored
    if (ignore.defined()) {
        // Ignored pixels are neither predicted nor labelled, and not counted among the negatives either; a
        // one-plane mask applies to every class, a per-class mask to its own.
        const torch::Tensor keep = (ignore < 0.5).to(torch::kFloat).expand_as(logits).contiguous();
        pred = pred * keep;
        label = label * keep;
        const torch::Tensor kept = keep.sum({0, 2, 3}).to(torch::kLong).contiguous();
        for (int64_t c = 0; c < classes; ++c) {
            scored[static_cast<size_t>(c)] = kept[c].item<int64_t>();
            ignored_ += plane - scored[static_cast<size_t>(c)];
        }
    }
    const auto per_class = [](const torch::Tensor& x) { return x.sum({0, 2, 3}).to(torch::kLong).contiguous(); };
    // Adds the counts of planes pr / lb (and their dilations) to out[c], plane c.
    const auto count = [&](const torch::Tensor& pr, const torch::Tensor& lb, const torch::Tensor& near_pr,
                           const torch::Tensor& near_lb, const std::vector<int64_t>& sc,
                           const std::vector<ClassCounts*>& out) {
        const torch::Tensor tp = per_class(pr * lb), p = per_class(pr), l = per_class(lb);
        const torch::Tensor tol_tp = per_class(pr * near_lb), tol_fn = per_class(lb * (1 - near_pr));
        for (size_t c = 0; c < out.size(); ++c) {
            ClassCounts& k = *out[c];
            const int64_t i = static_cast<int64_t>(c);
            const int64_t tpc = tp[i].item<int64_t>(), pc = p[i].item<int64_t>(), lc = l[i].item<int64_t>();
            k.tp += tpc;
            k.fp += pc - tpc;
            k.fn += lc - tpc;
            k.tn += sc[c] - pc - lc + tpc;
            k.tol_tp += tol_tp[i].item<int64_t>();
            k.tol_fp += pc - tol_tp[i].item<int64_t>();
            k.tol_fn += tol_fn[i].item<int64_t>();
        }
    };
    const torch::Tensor near_label = dilate(label, tolerance_px_), near_pred = dilate(pred, tolerance_px_);
    std::vector<ClassCounts*> per(static_cast<size_t>(classes));
    for (int64_t c = 0; c < classes; ++c) {
        ClassCounts& k = counts_[static_cast<size_t>(c)];
        per[static_cast<size_t>(c)] = &k;
        k.found_by.resize(static_cast<size_t>(classes), 0);
        const torch::Tensor found = per_class(label.select(1, c).unsqueeze(1) * near_pred);
        for (int64_t p = 0; p < classes; ++p) k.found_by[static_cast<size_t>(p)] += found[p].item<int64_t>();
    }
    count(pred, label, near_pred, near_label, scored, per);
    // The union over classes (a dilation of the union is the union of the dilations); a pixel is scored when any
    // class is.
    const auto any = [](const torch::Tensor& x) { return std::get<0>(x.max(1, true)); };
    const int64_t scored_any = ignore.defined() ? (ignore < 0.5).expand_as(logits).any(1).sum().item<int64_t>() : plane;
    count(any(pred), any(label), any(near_pred), any(near_label), {scored_any}, {&any_});
}

double Metrics::pixel_accuracy(int64_t c) const {
    const ClassCounts& k = counts_.at(static_cast<size_t>(c));
    return ratio(k.tp + k.tn, k.tp + k.tn + k.fp + k.fn);
}
double Metrics::iou(int64_t c) const {
    const ClassCounts& k = counts_.at(static_cast<size_t>(c));
    return ratio(k.tp, k.tp + k.fp + k.fn);
}
double tolerant_iou(const ClassCounts& k) { return ratio(k.tol_tp, k.tol_tp + k.tol_fp + k.tol_fn); }
double Metrics::tolerant_iou(int64_t c) const { return sio_train::tolerant_iou(counts_.at(static_cast<size_t>(c))); }
double Metrics::any_lane_tolerant_iou() const { return sio_train::tolerant_iou(any_); }
// Means over the classes that were scored at all: a class a per-class ignore mask left out everywhere (the
// aerial tiles' white solid) has no counts, and its 0/0 ratios (1.0) would inflate the mean.
double Metrics::class_mean(double (Metrics::*f)(int64_t) const) const {
    double s = 0;
    int64_t n = 0;
    for (size_t c = 0; c < counts_.size(); ++c) {
        const ClassCounts& k = counts_[c];
        if (k.tp + k.fp + k.fn + k.tn == 0) continue;
        s += (this->*f)(static_cast<int64_t>(c));
        ++n;
    }
    return n == 0 ? 1.0 : s / static_cast<double>(n);
}
double Metrics::pixel_accuracy_mean() const { return class_mean(&Metrics::pixel_accuracy); }
double Metrics::miou() const { return class_mean(&Metrics::iou); }
double Metrics::tolerant_miou() const { return class_mean(&Metrics::tolerant_iou); }
double Metrics::ignored_fraction() const {
    return pixels_ == 0 ? 0.0 : static_cast<double>(ignored_) / static_cast<double>(pixels_);
}
double Metrics::positive_fraction() const {
    int64_t pos = 0, all = 0;
    for (const ClassCounts& k : counts_) {
        pos += k.tp + k.fn;
        all += k.tp + k.fn + k.fp + k.tn;
    }
    return ratio(pos, all);
}

}  // namespace sio_train
