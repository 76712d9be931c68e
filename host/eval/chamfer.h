#pragma once
// MapTR-style Chamfer precision / recall / F1 of two vector maps, per lane class, at several thresholds: both
// maps' polylines are sampled every step_m along their arc length; a predicted sample is a true positive when
// the nearest ground-truth polyline of the same class is closer than the threshold, a ground-truth sample is
// recalled when the nearest predicted polyline of the same class does. Distances are to the other map's
// segments (exact), not to its samples. See docs/METRICS.md "Chamfer precision and recall".
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "host/eval/map_metrics.h"

namespace host::eval {

struct ChamferCounts {
    int64_t predicted_points = 0;
    int64_t predicted_tp = 0;  // predicted samples closer than the threshold to the ground truth
    int64_t ground_truth_points = 0;
    int64_t ground_truth_tp = 0;  // ground-truth samples closer than the threshold to the prediction
    double precision() const;     // predicted_tp / predicted_points (NaN when 0 / 0)
    double recall() const;        // ground_truth_tp / ground_truth_points
    // 2 P R / (P + R), an undefined P or R counting as 0; 0 when P + R = 0; NaN when neither side has points.
    double f1() const;
};

struct ChamferAt {
    double threshold_m = 0.0;
    std::array<ChamferCounts, kNumClasses> per_class{};
    ChamferCounts total;  // the per-class counts summed (micro average over classes)
};

// Samples at arc length 0, step, 2 step, ... (< L) and the last point; consecutive duplicate points ignored;
// empty for a polyline shorter than 1e-9 m. Throws on a non-finite point or step_m <= 0.
std::vector<Eigen::Vector2d> sample_polyline(const std::vector<Eigen::Vector2d>& points, double step_m);

// One entry per threshold, in the given order. Thresholds must be finite and > 0.
std::vector<ChamferAt> chamfer_scores(std::span<const EvalPolyline> predicted,
                                      std::span<const EvalPolyline> ground_truth, std::span<const double> thresholds_m,
                                      double step_m);

}  // namespace host::eval
