#pragma once
// Validation metrics as in the paper's Tables II-III: pixel accuracy and IoU per lane class at threshold
// 0.5, plus a tolerant IoU (docs/design/training.md) because labels are 1 px wide.
#include <torch/torch.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace sio_train {

struct ClassCounts {
    int64_t tp = 0, fp = 0, fn = 0, tn = 0;
    int64_t tol_tp = 0, tol_fp = 0, tol_fn = 0;  // with the tolerance band
    // found_by[p]: label pixels of this class with a prediction of class p within the band (per-class counts
    // only): the tolerant confusion, e.g. yellow lines drawn as white broken ones.
    std::vector<int64_t> found_by;
};

// TP_tol / (TP_tol + FP_tol + FN_tol) of one set of counts (1 when there is nothing to count).
double tolerant_iou(const ClassCounts& k);

class Metrics {
public:
    // tolerance_px: a predicted pixel within this Chebyshev distance of a label pixel counts as a hit, and a
    // label pixel within it of a prediction as found; 0 gives the plain IoU.
    // threshold: a pixel is predicted when its probability exceeds it (0.5: logit > 0).
    explicit Metrics(int64_t classes, int64_t tolerance_px = 2, double threshold = 0.5);

    // logits and target [N, C, H, W] (target 0/1); prediction = sigmoid(logit) > threshold. ignore (optional)
    // [N, 1, H, W], 1 = not counted in any class: neither TP, FP, FN nor TN (plain and tolerant).
    void add(const torch::Tensor& logits, const torch::Tensor& target, const torch::Tensor& ignore = {});

    double pixel_accuracy(int64_t c) const;  // (TP + TN) / pixels of class plane c
    double pixel_accuracy_mean() const;      // over classes
    double iou(int64_t c) const;             // TP / (TP + FP + FN); 1 when the class is absent and never predicted
    double miou() const;
    double tolerant_iou(int64_t c) const;  // TP_tol / (TP_tol + FP_tol + FN_tol)
    double tolerant_miou() const;
    double positive_fraction() const;  // label pixels / all pixels (the paper's "~1%")
    double ignored_fraction() const;   // ignored (pixel, class) elements / all of them
    int64_t ignored_pixels() const {
        return ignored_;
    }  // (pixel, class) elements not scored: a one-plane mask counts once per class
    int64_t tolerance_px() const { return tolerance_px_; }
    double threshold() const { return threshold_; }
    const std::vector<ClassCounts>& counts() const { return counts_; }
    // Class-agnostic counts: a pixel is predicted / labelled when any class is (after the ignore mask). Tells a
    // line that was not seen (FN here too) from one seen with the wrong class (FN of its class only).
    const ClassCounts& any_lane() const { return any_; }
    double any_lane_tolerant_iou() const;

private:
    std::vector<ClassCounts> counts_;
    ClassCounts any_;
    double class_mean(double (Metrics::*f)(int64_t) const) const;
    int64_t ignored_ = 0, pixels_ = 0;  // (pixel, class) elements
    int64_t tolerance_px_;
    double threshold_;
};

}  // namespace sio_train
