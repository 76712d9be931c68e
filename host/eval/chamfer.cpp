// Chamfer precision / recall by nearest-segment queries on a uniform grid (docs/METRICS.md).
#include "host/eval/chamfer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <tuple>

#include "host/eval/cell_columns.h"
#include "host/eval/error.h"

namespace host::eval {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double point_segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const Eigen::Vector2d ab = b - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    return (a + t * ab - p).norm();
}

// The segments of one class of one map in a uniform grid of cell_m cells. Segments are cut into pieces no
// longer than a cell before insertion, so that a long diagonal segment fills a strip of cells, not its bbox.
class SegmentGrid {
public:
    SegmentGrid(std::span<const EvalPolyline> polylines, LaneClass cls, double cell_m) : cell_m_(cell_m) {
        for (const EvalPolyline& pl : polylines) {
            if (pl.lane_class != cls) continue;
            for (size_t i = 1; i < pl.points_local.size(); ++i) {
                const Eigen::Vector2d a = pl.points_local[i - 1], b = pl.points_local[i];
                const int pieces = std::max(1, static_cast<int>(std::ceil((b - a).norm() / cell_m)));
                for (int k = 0; k < pieces; ++k) {
                    const Eigen::Vector2d pa = a + (b - a) * (static_cast<double>(k) / pieces);
                    const Eigen::Vector2d pb = a + (b - a) * (static_cast<double>(k + 1) / pieces);
                    add(pa, pb);
                }
            }
        }
        std::sort(items_.begin(), items_.end(), [](const Item& x, const Item& y) {
            return std::tie(x.cx, x.cy, x.seg) < std::tie(y.cx, y.cy, y.seg);
        });
        columns_ = detail::CellColumns(items_, [](const Item& it) { return it.cx; });
    }

    // The distance to the nearest segment, or infinity when none lies within cell_m.
    double nearest_within_cell(const Eigen::Vector2d& p) const {
        double best = kInf;
        const int64_t x0 = cell(p.x() - cell_m_), x1 = cell(p.x() + cell_m_);
        const int64_t y0 = cell(p.y() - cell_m_), y1 = cell(p.y() + cell_m_);
        for (int64_t x = x0; x <= x1; ++x) {
            const auto [first, last] = columns_.column(x, items_.size());
            const auto begin = items_.begin() + static_cast<std::ptrdiff_t>(first);
            const auto end = items_.begin() + static_cast<std::ptrdiff_t>(last);
            for (int64_t y = y0; y <= y1; ++y) {
                auto it = std::lower_bound(begin, end, Item{x, y, 0}, [](const Item& u, const Item& v) {
                    return std::tie(u.cx, u.cy, u.seg) < std::tie(v.cx, v.cy, v.seg);
                });
                for (; it != end && it->cx == x && it->cy == y; ++it) {
                    const auto& s = segments_[static_cast<size_t>(it->seg)];
                    best = std::min(best, point_segment_distance(p, s.first, s.second));
                }
            }
        }
        return best <= cell_m_ ? best : kInf;
    }

private:
    struct Item {
        int64_t cx, cy;
        int64_t seg;
    };
    int64_t cell(double v_m) const { return static_cast<int64_t>(std::floor(v_m / cell_m_)); }
    void add(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
        const auto seg = static_cast<int64_t>(segments_.size());
        segments_.emplace_back(a, b);
        for (int64_t x = cell(std::min(a.x(), b.x())); x <= cell(std::max(a.x(), b.x())); ++x)
            for (int64_t y = cell(std::min(a.y(), b.y())); y <= cell(std::max(a.y(), b.y())); ++y)
                items_.push_back({x, y, seg});
    }

    double cell_m_;
    std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> segments_;
    std::vector<Item> items_;
    detail::CellColumns columns_;
};

double ratio(int64_t num, int64_t den) {
    return den > 0 ? static_cast<double>(num) / static_cast<double>(den) : std::numeric_limits<double>::quiet_NaN();
}

// For every sample of `from` of class cls: its distance to the nearest polyline of `to` of that class (infinity
// beyond max_threshold_m).
std::vector<double> sample_distances(std::span<const EvalPolyline> from, std::span<const EvalPolyline> to,
                                     LaneClass cls, double step_m, double max_threshold_m) {
    const SegmentGrid grid(to, cls, max_threshold_m);
    std::vector<double> out;
    for (const EvalPolyline& pl : from) {
        if (pl.lane_class != cls) continue;
        for (const Eigen::Vector2d& p : sample_polyline(pl.points_local, step_m))
            out.push_back(grid.nearest_within_cell(p));
    }
    return out;
}

}  // namespace

double ChamferCounts::precision() const { return ratio(predicted_tp, predicted_points); }
double ChamferCounts::recall() const { return ratio(ground_truth_tp, ground_truth_points); }
double ChamferCounts::f1() const {
    if (predicted_points == 0 && ground_truth_points == 0) return std::numeric_limits<double>::quiet_NaN();
    // A side without points (a class the map invents or misses entirely) scores 0 there.
    const double p = predicted_points > 0 ? precision() : 0.0, r = ground_truth_points > 0 ? recall() : 0.0;
    return p + r > 0.0 ? 2.0 * p * r / (p + r) : 0.0;
}

std::vector<Eigen::Vector2d> sample_polyline(const std::vector<Eigen::Vector2d>& points, double step_m) {
    if (!std::isfinite(step_m) || step_m <= 0.0) throw Error("host::eval::sample_polyline: step_m must be > 0");
    std::vector<Eigen::Vector2d> pts;
    for (const Eigen::Vector2d& p : points) {
        if (!std::isfinite(p.x()) || !std::isfinite(p.y()))
            throw Error("host::eval::sample_polyline: a polyline has a non-finite point");
        if (pts.empty() || (p - pts.back()).norm() > 0.0) pts.push_back(p);
    }
    double length_m = 0.0;
    for (size_t i = 1; i < pts.size(); ++i) length_m += (pts[i] - pts[i - 1]).norm();
    std::vector<Eigen::Vector2d> out;
    if (pts.size() < 2 || length_m < 1e-9) return out;
    // Samples at k * step (k counted, not accumulated, so that long lines do not drift).
    size_t seg = 1;
    double seg_start_m = 0.0;
    for (int64_t k = 0;; ++k) {
        const double s = static_cast<double>(k) * step_m;
        if (s >= length_m - 1e-9) break;
        while (seg + 1 < pts.size() && seg_start_m + (pts[seg] - pts[seg - 1]).norm() < s) {
            seg_start_m += (pts[seg] - pts[seg - 1]).norm();
            ++seg;
        }
        const double seg_len = (pts[seg] - pts[seg - 1]).norm();
        const double t = std::clamp((s - seg_start_m) / seg_len, 0.0, 1.0);
        out.push_back(pts[seg - 1] + t * (pts[seg] - pts[seg - 1]));
    }
    out.push_back(pts.back());
    return out;
}

std::vector<ChamferAt> chamfer_scores(std::span<const EvalPolyline> predicted,
                                      std::span<const EvalPolyline> ground_truth, std::span<const double> thresholds_m,
                                      double step_m) {
    double max_t = 0.0;
    for (double t : thresholds_m) {
        if (!std::isfinite(t) || t <= 0.0)
            throw Error("host::eval::chamfer_scores: a threshold is not finite and > 0: " + std::to_string(t));
        max_t = std::max(max_t, t);
    }
    // Checked up front: the grid turns coordinates into cell numbers, which a NaN would make undefined.
    for (auto map : {predicted, ground_truth})
        for (const EvalPolyline& pl : map)
            for (const Eigen::Vector2d& p : pl.points_local)
                if (!std::isfinite(p.x()) || !std::isfinite(p.y()))
                    throw Error("host::eval::chamfer_scores: a polyline has a non-finite point");
    std::vector<ChamferAt> out(thresholds_m.size());
    for (size_t i = 0; i < thresholds_m.size(); ++i) out[i].threshold_m = thresholds_m[i];
    if (thresholds_m.empty()) return out;
    for (int c = 0; c < kNumClasses; ++c) {
        const auto cls = static_cast<LaneClass>(c);
        const std::vector<double> pred_d = sample_distances(predicted, ground_truth, cls, step_m, max_t);
        const std::vector<double> gt_d = sample_distances(ground_truth, predicted, cls, step_m, max_t);
        for (ChamferAt& at : out) {
            ChamferCounts& k = at.per_class[static_cast<size_t>(c)];
            k.predicted_points = static_cast<int64_t>(pred_d.size());
            k.ground_truth_points = static_cast<int64_t>(gt_d.size());
            for (double d : pred_d) k.predicted_tp += d < at.threshold_m ? 1 : 0;
            for (double d : gt_d) k.ground_truth_tp += d < at.threshold_m ? 1 : 0;
            at.total.predicted_points += k.predicted_points;
            at.total.predicted_tp += k.predicted_tp;
            at.total.ground_truth_points += k.ground_truth_points;
            at.total.ground_truth_tp += k.ground_truth_tp;
        }
    }
    return out;
}

}  // namespace host::eval
