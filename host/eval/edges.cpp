// Polylines -> edges, the edge cost, and the gated one-to-one matching (docs/METRICS.md "Edges", "Matching").
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <tuple>

#include "host/eval/detail.h"
#include "host/eval/error.h"
#include "host/eval/map_metrics.h"
#include "host/mapper/assignment.h"

namespace host::eval {

namespace {

bool finite(const Eigen::Vector2d& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

struct Candidate {
    int32_t constructed;
    int32_t ground_truth;
    double cost_m;
    bool reversed;
};

int64_t cell_of(double v_m, double cell_m) { return static_cast<int64_t>(std::floor(v_m / cell_m)); }

// Every (constructed, ground truth) pair with cost < gate, sorted by (constructed, ground truth). A grid of
// ground-truth midpoints with cells of gate_m: |mid_c - mid_g| <= cost, so a pair within the gate has its
// midpoints in neighbouring cells.
std::vector<Candidate> gated_pairs(const std::vector<Edge>& constructed, const std::vector<Edge>& ground_truth,
                                   const EvalOptions& opt) {
    struct Keyed {
        int64_t cx, cy;
        int32_t index;
    };
    std::vector<Keyed> grid;
    grid.reserve(ground_truth.size());
    for (size_t j = 0; j < ground_truth.size(); ++j) {
        const Eigen::Vector2d mid = 0.5 * (ground_truth[j].start_local + ground_truth[j].end_local);
        grid.push_back({cell_of(mid.x(), opt.gate_m), cell_of(mid.y(), opt.gate_m), static_cast<int32_t>(j)});
    }
    const auto key = [](const Keyed& k) { return std::tie(k.cx, k.cy, k.index); };
    std::sort(grid.begin(), grid.end(), [&](const Keyed& a, const Keyed& b) { return key(a) < key(b); });

    std::vector<Candidate> out;
    std::vector<Candidate> row;
    for (size_t i = 0; i < constructed.size(); ++i) {
        const Edge& c = constructed[i];
        const Eigen::Vector2d mid = 0.5 * (c.start_local + c.end_local);
        const int64_t cx = cell_of(mid.x(), opt.gate_m), cy = cell_of(mid.y(), opt.gate_m);
        row.clear();
        for (int64_t x = cx - 1; x <= cx + 1; ++x) {
            for (int64_t y = cy - 1; y <= cy + 1; ++y) {
                const Keyed lo{x, y, std::numeric_limits<int32_t>::min()};
                auto it = std::lower_bound(grid.begin(), grid.end(), lo,
                                           [&](const Keyed& a, const Keyed& b) { return key(a) < key(b); });
                for (; it != grid.end() && it->cx == x && it->cy == y; ++it) {
                    const Edge& g = ground_truth[static_cast<size_t>(it->index)];
                    if (opt.class_aware && g.lane_class != c.lane_class) continue;
                    bool reversed = false;
                    const double cost = edge_cost_m(c, g, opt.orientation_free, &reversed);
                    if (cost < opt.gate_m) row.push_back({static_cast<int32_t>(i), it->index, cost, reversed});
                }
            }
        }
        std::sort(row.begin(), row.end(),
                  [](const Candidate& a, const Candidate& b) { return a.ground_truth < b.ground_truth; });
        out.insert(out.end(), row.begin(), row.end());
    }
    return out;
}

// The exact arc length of each line's polyline: the edges are chords, so their sum would shorten every curve.
void set_polyline_lengths(std::span<const EvalPolyline> polylines, std::vector<EdgeLine>& lines) {
    for (EdgeLine& l : lines) {
        const auto i = static_cast<size_t>(l.polyline);
        l.length_m =
            detail::arc_lengths(detail::distinct_points(polylines[i].points_local, i, "host::eval::match_edges"))
                .back();
    }
}

}  // namespace

namespace detail {

std::vector<Eigen::Vector2d> distinct_points(const std::vector<Eigen::Vector2d>& points, size_t polyline,
                                             const char* function) {
    std::vector<Eigen::Vector2d> out;
    out.reserve(points.size());
    for (const Eigen::Vector2d& p : points) {
        if (!finite(p))
            throw Error(std::string(function) + ": polyline " + std::to_string(polyline) + " has a non-finite point");
        if (out.empty() || (p - out.back()).norm() > 0.0) out.push_back(p);
    }
    return out;
}

std::vector<double> arc_lengths(const std::vector<Eigen::Vector2d>& pts) {
    std::vector<double> arc(pts.size(), 0.0);
    for (size_t i = 1; i < pts.size(); ++i) arc[i] = arc[i - 1] + (pts[i] - pts[i - 1]).norm();
    return arc;
}

void append_edges_at(const std::vector<Eigen::Vector2d>& pts, const std::vector<double>& arc,
                     const std::vector<double>& cuts, LaneClass cls, int32_t polyline, std::vector<Edge>& out) {
    std::vector<Eigen::Vector2d> vertices;
    vertices.reserve(cuts.size());
    vertices.push_back(pts.front());
    size_t seg = 1;
    for (size_t k = 1; k + 1 < cuts.size(); ++k) {
        const double s = cuts[k];
        while (seg + 1 < pts.size() && arc[seg] < s) ++seg;
        const double t = std::clamp((s - arc[seg - 1]) / (arc[seg] - arc[seg - 1]), 0.0, 1.0);
        vertices.push_back(pts[seg - 1] + t * (pts[seg] - pts[seg - 1]));
    }
    vertices.push_back(pts.back());
    for (size_t k = 0; k + 1 < vertices.size(); ++k)
        out.push_back(Edge{vertices[k], vertices[k + 1], cls, polyline, static_cast<int32_t>(k)});
}

void append_equal_cuts(double from, double to, double edge_length_m, std::vector<double>& cuts) {
    const int64_t n = std::max<int64_t>(1, std::llround((to - from) / edge_length_m));
    for (int64_t k = 1; k < n; ++k)
        cuts.push_back(from + (to - from) * static_cast<double>(k) / static_cast<double>(n));
}

std::vector<EdgeLine> lines_of_edges(const std::vector<Edge>& edges) {
    std::vector<EdgeLine> pieces;
    pieces.reserve(edges.size());
    for (const Edge& e : edges) pieces.push_back({e.polyline, e.lane_class, (e.end_local - e.start_local).norm()});
    // Stable, so that the first edge of a line (in input order) gives its class.
    std::stable_sort(pieces.begin(), pieces.end(),
                     [](const EdgeLine& a, const EdgeLine& b) { return a.polyline < b.polyline; });
    std::vector<EdgeLine> out;
    for (const EdgeLine& p : pieces) {
        if (!out.empty() && out.back().polyline == p.polyline)
            out.back().length_m += p.length_m;
        else
            out.push_back(p);
    }
    return out;
}

}  // namespace detail

std::string_view lane_class_name(LaneClass cls) {
    switch (cls) {
        case LaneClass::kWhiteBroken: return "white_broken";
        case LaneClass::kWhiteSolid: return "white_solid";
        case LaneClass::kYellow: return "yellow";
    }
    return "unknown";
}

std::vector<EvalPolyline> lane_polylines(const hdmap::Map& map) {
    std::vector<EvalPolyline> out;
    for (const hdmap::Boundary& b : map.boundaries)
        if (const auto cls = b.lane_class()) out.push_back(EvalPolyline{b.points_local, *cls});
    return out;
}

void validate(const EvalOptions& o) {
    const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
    if (!positive(o.edge_length_m)) throw Error("host::eval::EvalOptions: edge_length_m must be finite and > 0");
    if (!positive(o.gate_m)) throw Error("host::eval::EvalOptions: gate_m must be finite and > 0");
    if (!positive(o.chamfer_step_m)) throw Error("host::eval::EvalOptions: chamfer_step_m must be finite and > 0");
    for (double t : o.accuracy_thresholds_m)
        if (!positive(t)) throw Error("host::eval::EvalOptions: every accuracy_thresholds_m must be finite and > 0");
    for (double t : o.chamfer_thresholds_m)
        if (!positive(t)) throw Error("host::eval::EvalOptions: every chamfer_thresholds_m must be finite and > 0");
}

std::vector<Edge> split_into_edges(std::span<const EvalPolyline> polylines, double edge_length_m) {
    if (!std::isfinite(edge_length_m) || edge_length_m <= 0.0)
        throw Error("host::eval::split_into_edges: edge_length_m must be finite and > 0");
    std::vector<Edge> out;
    for (size_t i = 0; i < polylines.size(); ++i) {
        const std::vector<Eigen::Vector2d> pts =
            detail::distinct_points(polylines[i].points_local, i, "host::eval::split_into_edges");
        if (pts.size() < 2) continue;
        const std::vector<double> arc = detail::arc_lengths(pts);
        if (arc.back() < 1e-9) continue;
        // Equal pieces: the vertex set of a polyline and of its reverse are the same, so the metrics do not
        // depend on the direction in which a source happens to store a line.
        std::vector<double> cuts = {0.0};
        detail::append_equal_cuts(0.0, arc.back(), edge_length_m, cuts);
        cuts.push_back(arc.back());
        detail::append_edges_at(pts, arc, cuts, polylines[i].lane_class, static_cast<int32_t>(i), out);
    }
    return out;
}

double edge_cost_m(const Edge& c, const Edge& g, bool orientation_free, bool* reversed) {
    const double same = 0.5 * ((c.start_local - g.start_local).norm() + (c.end_local - g.end_local).norm());
    double cost = same;
    bool rev = false;
    if (orientation_free) {
        const double flipped = 0.5 * ((c.start_local - g.end_local).norm() + (c.end_local - g.start_local).norm());
        if (flipped < same) {
            cost = flipped;
            rev = true;
        }
    }
    if (reversed) *reversed = rev;
    return cost;
}

EdgeMatching match_edges(std::span<const EvalPolyline> constructed, std::span<const EvalPolyline> ground_truth,
                         const EvalOptions& options) {
    validate(options);
    std::vector<Edge> gt = split_into_edges(ground_truth, options.edge_length_m);
    std::vector<Edge> built = options.split == EdgeSplit::kAnchored
                                  ? split_anchored(constructed, gt, options)
                                  : split_into_edges(constructed, options.edge_length_m);
    EdgeMatching out = match_edges(std::move(built), std::move(gt), options);
    set_polyline_lengths(constructed, out.constructed_lines);
    set_polyline_lengths(ground_truth, out.ground_truth_lines);
    return out;
}

EdgeMatching match_edges(std::vector<Edge> constructed, std::vector<Edge> ground_truth, const EvalOptions& options) {
    validate(options);
    constexpr size_t kMaxEdges = static_cast<size_t>(std::numeric_limits<int32_t>::max());
    if (constructed.size() > kMaxEdges || ground_truth.size() > kMaxEdges)
        throw Error("host::eval::match_edges: more than 2^31 - 1 edges");
    for (const auto* edges : {&constructed, &ground_truth})
        for (const Edge& e : *edges)
            if (!finite(e.start_local) || !finite(e.end_local))
                throw Error("host::eval::match_edges: an edge has a non-finite vertex");
    EdgeMatching out;
    out.constructed = std::move(constructed);
    out.ground_truth = std::move(ground_truth);
    const std::vector<Candidate> cand = gated_pairs(out.constructed, out.ground_truth, options);
    out.candidate_pairs = static_cast<int64_t>(cand.size());
    out.constructed_lines = detail::lines_of_edges(out.constructed);
    out.ground_truth_lines = detail::lines_of_edges(out.ground_truth);

    // With B > (pairs in any matching) * gate, one more pair always outweighs any saving of cost.
    const double n_max = static_cast<double>(std::min(out.constructed.size(), out.ground_truth.size()));
    const double base =
        options.objective == MatchObjective::kMissPenalty ? options.gate_m : options.gate_m * (n_max + 1.0);
    std::vector<mapper::WeightedPair> entries;
    entries.reserve(cand.size());
    for (const Candidate& c : cand) entries.push_back({c.constructed, c.ground_truth, base - c.cost_m});
    const mapper::AssignmentResult result = mapper::max_weight_assignment(
        static_cast<int32_t>(out.constructed.size()), static_cast<int32_t>(out.ground_truth.size()), entries);

    out.matches.reserve(result.pairs.size());
    for (const mapper::WeightedPair& p : result.pairs) {
        const auto it = std::lower_bound(cand.begin(), cand.end(), p, [](const Candidate& a, const auto& b) {
            return std::tie(a.constructed, a.ground_truth) < std::tie(b.row, b.col);
        });
        out.matches.push_back({it->constructed, it->ground_truth, it->cost_m, it->reversed});
    }
    std::sort(out.matches.begin(), out.matches.end(),
              [](const EdgeMatch& a, const EdgeMatch& b) { return a.constructed < b.constructed; });
    return out;
}

}  // namespace host::eval
