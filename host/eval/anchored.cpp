// Constructed lines cut opposite the ground-truth vertices (docs/METRICS.md "Anchored edges").
#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>

#include "host/eval/detail.h"
#include "host/eval/error.h"
#include "host/eval/map_metrics.h"

namespace host::eval {

namespace {

// A ground-truth edge vertex with the unit direction of its edge.
struct Anchor {
    int64_t cx, cy;
    Eigen::Vector2d p_local;
    Eigen::Vector2d dir;
    LaneClass cls;
    int32_t gt_polyline;
};

// An anchor seen from one segment of one constructed line.
struct Hit {
    int64_t anchor;
    double dist_m;
    int32_t polyline;
    double s_m;               // arc position of the anchor's closest point on that line
    Eigen::Vector2d q_local;  // that point
};

// A line crossing at more than this angle (45 degrees) is another lane line, not this one seen again.
constexpr double kMinAbsCos = 0.70710678118654752;

int64_t cell_of(double v_m, double cell_m) { return static_cast<int64_t>(std::floor(v_m / cell_m)); }

double point_segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const Eigen::Vector2d ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    return (a + t * ab - p).norm();
}

// The ground-truth edges in a grid of gate_m cells, to ask which ground-truth line is nearest to a point.
class GroundTruthGrid {
public:
    GroundTruthGrid(std::span<const Edge> edges, double cell_m) : edges_(edges), cell_m_(cell_m) {
        for (size_t k = 0; k < edges.size(); ++k) {
            const Edge& e = edges[k];
            for (int64_t x = cell_of(std::min(e.start_local.x(), e.end_local.x()), cell_m);
                 x <= cell_of(std::max(e.start_local.x(), e.end_local.x()), cell_m); ++x)
                for (int64_t y = cell_of(std::min(e.start_local.y(), e.end_local.y()), cell_m);
                     y <= cell_of(std::max(e.start_local.y(), e.end_local.y()), cell_m); ++y)
                    items_.push_back({x, y, static_cast<int64_t>(k)});
        }
        std::sort(items_.begin(), items_.end());
    }

    // Whether no ground-truth line other than `polyline` passes closer to q than `polyline` does (checked up
    // to cell_m from q, beyond which no anchor is used anyway).
    bool nearest_is(const Eigen::Vector2d& q, int32_t polyline) const {
        double own = 1e300, other = 1e300;
        for (int64_t x = cell_of(q.x() - cell_m_, cell_m_); x <= cell_of(q.x() + cell_m_, cell_m_); ++x) {
            for (int64_t y = cell_of(q.y() - cell_m_, cell_m_); y <= cell_of(q.y() + cell_m_, cell_m_); ++y) {
                auto it =
                    std::lower_bound(items_.begin(), items_.end(), std::tuple<int64_t, int64_t, int64_t>(x, y, 0));
                for (; it != items_.end() && std::get<0>(*it) == x && std::get<1>(*it) == y; ++it) {
                    const Edge& e = edges_[static_cast<size_t>(std::get<2>(*it))];
                    double& best = e.polyline == polyline ? own : other;
                    best = std::min(best, point_segment_distance(q, e.start_local, e.end_local));
                }
            }
        }
        return own <= other + 1e-9;
    }

private:
    std::span<const Edge> edges_;
    double cell_m_;
    std::vector<std::tuple<int64_t, int64_t, int64_t>> items_;
};

void collect_hits(const std::vector<Eigen::Vector2d>& pts, const std::vector<double>& arc, LaneClass cls,
                  int32_t polyline, const std::vector<Anchor>& grid, const EvalOptions& opt, std::vector<Hit>& hits) {
    const double g = opt.gate_m;
    for (size_t i = 1; i < pts.size(); ++i) {
        const Eigen::Vector2d a = pts[i - 1], b = pts[i], ab = b - a;
        const double len = ab.norm();
        const int64_t x0 = cell_of(std::min(a.x(), b.x()) - g, g), x1 = cell_of(std::max(a.x(), b.x()) + g, g);
        const int64_t y0 = cell_of(std::min(a.y(), b.y()) - g, g), y1 = cell_of(std::max(a.y(), b.y()) + g, g);
        for (int64_t x = x0; x <= x1; ++x) {
            for (int64_t y = y0; y <= y1; ++y) {
                auto it = std::lower_bound(
                    grid.begin(), grid.end(), std::pair(x, y),
                    [](const Anchor& u, const auto& v) { return std::tie(u.cx, u.cy) < std::tie(v.first, v.second); });
                for (; it != grid.end() && it->cx == x && it->cy == y; ++it) {
                    if (opt.class_aware && it->cls != cls) continue;
                    if (std::abs(it->dir.dot(ab) / len) < kMinAbsCos) continue;
                    const double t = std::clamp((it->p_local - a).dot(ab) / (len * len), 0.0, 1.0);
                    const double d = (a + t * ab - it->p_local).norm();
                    if (d < g) hits.push_back({it - grid.begin(), d, polyline, arc[i - 1] + t * len, a + t * ab});
                }
            }
        }
    }
}

// The cuts of one line: its anchors by increasing distance, each kept when at least min_gap_m from every kept
// one and from both ends (so the line's nearest anchors win a conflict), then equal pieces in long gaps.
std::vector<double> cuts_of(std::vector<std::pair<double, double>> dist_and_s, double length_m,
                            const EvalOptions& opt) {
    const double min_gap_m = 0.25 * opt.edge_length_m, max_gap_m = 1.5 * opt.edge_length_m;
    std::sort(dist_and_s.begin(), dist_and_s.end());
    std::set<double> kept;
    for (const auto& [d, s] : dist_and_s) {
        if (s < min_gap_m || length_m - s < min_gap_m) continue;
        const auto next = kept.lower_bound(s);
        if (next != kept.end() && *next - s < min_gap_m) continue;
        if (next != kept.begin() && s - *std::prev(next) < min_gap_m) continue;
        kept.insert(s);
    }
    kept.insert(length_m);
    std::vector<double> cuts = {0.0};
    for (double s : kept) {
        if (s - cuts.back() > max_gap_m) detail::append_equal_cuts(cuts.back(), s, opt.edge_length_m, cuts);
        cuts.push_back(s);
    }
    return cuts;
}

}  // namespace

std::vector<Edge> split_anchored(std::span<const EvalPolyline> constructed, std::span<const Edge> ground_truth,
                                 const EvalOptions& options) {
    validate(options);
    std::vector<Anchor> grid;
    grid.reserve(2 * ground_truth.size());
    for (const Edge& e : ground_truth) {
        const Eigen::Vector2d d = e.end_local - e.start_local;
        if (!std::isfinite(d.x()) || !std::isfinite(d.y()))
            throw Error("host::eval::split_anchored: a ground-truth edge has a non-finite vertex");
        if (d.norm() <= 0.0) continue;
        for (const Eigen::Vector2d& p : {e.start_local, e.end_local})
            grid.push_back({cell_of(p.x(), options.gate_m), cell_of(p.y(), options.gate_m), p, d / d.norm(),
                            e.lane_class, e.polyline});
    }
    std::sort(grid.begin(), grid.end(), [](const Anchor& u, const Anchor& v) {
        return std::tie(u.cx, u.cy, u.p_local.x(), u.p_local.y()) < std::tie(v.cx, v.cy, v.p_local.x(), v.p_local.y());
    });

    std::vector<std::vector<Eigen::Vector2d>> pts(constructed.size());
    std::vector<std::vector<double>> arc(constructed.size());
    std::vector<Hit> hits;
    for (size_t i = 0; i < constructed.size(); ++i) {
        pts[i] = detail::distinct_points(constructed[i].points_local, i, "host::eval::split_anchored");
        if (pts[i].size() < 2) continue;
        arc[i] = detail::arc_lengths(pts[i]);
        if (arc[i].back() < 1e-9) continue;
        collect_hits(pts[i], arc[i], constructed[i].lane_class, static_cast<int32_t>(i), grid, options, hits);
    }
    // An anchor cuts only the constructed line nearest to it, and only where its own ground-truth line is the
    // nearest one to that line: a neighbouring line's vertices never cut this one, mapped or not.
    std::sort(hits.begin(), hits.end(), [](const Hit& u, const Hit& v) {
        return std::tie(u.anchor, u.dist_m, u.polyline, u.s_m) < std::tie(v.anchor, v.dist_m, v.polyline, v.s_m);
    });
    const GroundTruthGrid gt_grid(ground_truth, options.gate_m);
    std::vector<std::vector<std::pair<double, double>>> per_line(constructed.size());
    for (size_t k = 0; k < hits.size(); ++k) {
        if (k > 0 && hits[k].anchor == hits[k - 1].anchor) continue;
        if (!gt_grid.nearest_is(hits[k].q_local, grid[static_cast<size_t>(hits[k].anchor)].gt_polyline)) continue;
        per_line[static_cast<size_t>(hits[k].polyline)].emplace_back(hits[k].dist_m, hits[k].s_m);
    }

    std::vector<Edge> out;
    for (size_t i = 0; i < constructed.size(); ++i) {
        if (pts[i].size() < 2 || arc[i].back() < 1e-9) continue;
        detail::append_edges_at(pts[i], arc[i], cuts_of(std::move(per_line[i]), arc[i].back(), options),
                                constructed[i].lane_class, static_cast<int32_t>(i), out);
    }
    return out;
}

}  // namespace host::eval
