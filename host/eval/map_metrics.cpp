// C_m, A_m(theta), D_v, the class confusion of matched edges (docs/METRICS.md "Map metrics") and the
// precision side: edge precision, F-score, length ratio, fragmentation ("Precision, length and fragmentation").
#include "host/eval/map_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "host/eval/detail.h"
#include "host/eval/error.h"

namespace host::eval {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double pct(int64_t num, int64_t den) {
    return den > 0 ? 100.0 * static_cast<double>(num) / static_cast<double>(den) : kNaN;
}

int idx(LaneClass c) { return static_cast<int>(c); }
size_t slot(LaneClass c) { return static_cast<size_t>(idx(c)); }

double ratio(double num, double den) { return den > 0.0 ? num / den : kNaN; }

// Like ChamferCounts::f1: an undefined side counts as 0, so a class that one map lacks scores 0, not n/a.
double f_score_pct(double coverage_pct, double precision_pct) {
    if (std::isnan(coverage_pct) && std::isnan(precision_pct)) return kNaN;
    const double c = std::isnan(coverage_pct) ? 0.0 : coverage_pct;
    const double p = std::isnan(precision_pct) ? 0.0 : precision_pct;
    return c + p > 0.0 ? 2.0 * c * p / (c + p) : 0.0;
}

double median(std::vector<double> v) {
    if (v.empty()) return kNaN;
    const size_t h = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h), v.end());
    if (v.size() % 2 == 1) return v[h];
    return 0.5 * (v[h] + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h)));
}

// The lines of one side: from the matching, or, for an EdgeMatching put together by hand, from its edges.
std::vector<EdgeLine> lines_of(const std::vector<EdgeLine>& lines, const std::vector<Edge>& edges) {
    return lines.empty() && !edges.empty() ? detail::lines_of_edges(edges) : lines;
}

const EdgeLine& line_of(const std::vector<EdgeLine>& lines, int32_t polyline) {
    const auto it = std::lower_bound(lines.begin(), lines.end(), polyline,
                                     [](const EdgeLine& l, int32_t p) { return l.polyline < p; });
    if (it == lines.end() || it->polyline != polyline)
        throw Error("host::eval::map_metrics: an edge's polyline " + std::to_string(polyline) +
                    " is not among the matching's lines");
    return *it;
}

// Edge precision and the constructed lines' lengths, by the constructed class.
void constructed_side(const EdgeMatching& m, const std::vector<EdgeLine>& lines, MapMetrics& r) {
    std::array<std::vector<double>, kNumClasses> lengths;
    std::vector<double> all_lengths;
    for (const Edge& c : m.constructed) ++r.precision_per_class[slot(c.lane_class)].constructed_edges;
    for (const EdgeMatch& p : m.matches) {
        const Edge& c = m.constructed[static_cast<size_t>(p.constructed)];
        ++r.precision_per_class[slot(c.lane_class)].matched_constructed_edges;
    }
    for (const EdgeLine& l : lines) {
        PrecisionMetrics& pc = r.precision_per_class[slot(l.lane_class)];
        ++pc.constructed_lines;
        pc.constructed_length_m += l.length_m;
        lengths[slot(l.lane_class)].push_back(l.length_m);
        all_lengths.push_back(l.length_m);
    }
    for (size_t k = 0; k < kNumClasses; ++k) {
        PrecisionMetrics& pc = r.precision_per_class[k];
        pc.edge_precision_pct = pct(pc.matched_constructed_edges, pc.constructed_edges);
        pc.median_constructed_length_m = median(std::move(lengths[k]));
        r.precision.constructed_edges += pc.constructed_edges;
        r.precision.matched_constructed_edges += pc.matched_constructed_edges;
        r.precision.constructed_lines += pc.constructed_lines;
        r.precision.constructed_length_m += pc.constructed_length_m;
    }
    r.precision.edge_precision_pct = pct(r.precision.matched_constructed_edges, r.precision.constructed_edges);
    r.precision.median_constructed_length_m = median(std::move(all_lengths));
}

// The ground-truth lines' lengths and fragmentation, by the ground-truth class.
void ground_truth_side(const EdgeMatching& m, const std::vector<EdgeLine>& truth, MapMetrics& r) {
    // (ground-truth line, constructed line) for every match, deduplicated: a line drawn in n pieces has n.
    std::vector<std::pair<int32_t, int32_t>> joined;
    joined.reserve(m.matches.size());
    for (const EdgeMatch& p : m.matches) {
        joined.emplace_back(m.ground_truth[static_cast<size_t>(p.ground_truth)].polyline,
                            m.constructed[static_cast<size_t>(p.constructed)].polyline);
    }
    std::sort(joined.begin(), joined.end());
    joined.erase(std::unique(joined.begin(), joined.end()), joined.end());

    std::array<double, kNumClasses + 1> weighted{}, weight{};  // the last entry is the total
    for (const EdgeLine& g : truth) {
        PrecisionMetrics& pc = r.precision_per_class[slot(g.lane_class)];
        ++pc.ground_truth_lines;
        pc.ground_truth_length_m += g.length_m;
    }
    for (size_t i = 0; i < joined.size();) {
        size_t j = i;
        while (j < joined.size() && joined[j].first == joined[i].first) ++j;
        const EdgeLine& g = line_of(truth, joined[i].first);
        const auto k = slot(g.lane_class);
        ++r.precision_per_class[k].matched_ground_truth_lines;
        for (const size_t at : {k, size_t{kNumClasses}}) {
            weighted[at] += g.length_m * static_cast<double>(j - i);
            weight[at] += g.length_m;
        }
        i = j;
    }
    for (size_t k = 0; k < kNumClasses; ++k) {
        PrecisionMetrics& pc = r.precision_per_class[k];
        pc.fragmentation = ratio(weighted[k], weight[k]);  // NaN without a matched line
        r.precision.ground_truth_lines += pc.ground_truth_lines;
        r.precision.ground_truth_length_m += pc.ground_truth_length_m;
        r.precision.matched_ground_truth_lines += pc.matched_ground_truth_lines;
    }
    r.precision.fragmentation = ratio(weighted[kNumClasses], weight[kNumClasses]);
}

// Edge precision, F-score, length ratio, fragmentation and median line length, per class and total.
void precision_metrics(const EdgeMatching& m, MapMetrics& r) {
    const std::vector<EdgeLine> built = lines_of(m.constructed_lines, m.constructed);
    const std::vector<EdgeLine> truth = lines_of(m.ground_truth_lines, m.ground_truth);
    constructed_side(m, built, r);
    ground_truth_side(m, truth, r);
    for (size_t k = 0; k < kNumClasses; ++k) {
        PrecisionMetrics& pc = r.precision_per_class[k];
        pc.edge_f_score_pct = f_score_pct(r.per_class[k].coverage_pct, pc.edge_precision_pct);
        pc.length_ratio = ratio(pc.constructed_length_m, pc.ground_truth_length_m);
    }
    r.precision.edge_f_score_pct = f_score_pct(r.coverage_pct, r.precision.edge_precision_pct);
    r.precision.length_ratio = ratio(r.precision.constructed_length_m, r.precision.ground_truth_length_m);
}

}  // namespace

double map_accuracy_pct(const EdgeMatching& matching, double theta_m) {
    int64_t below = 0;
    for (const EdgeMatch& m : matching.matches) below += m.cost_m < theta_m ? 1 : 0;
    return pct(below, static_cast<int64_t>(matching.ground_truth.size()));
}

MapMetrics map_metrics(const EdgeMatching& matching, std::span<const double> accuracy_thresholds_m) {
    for (double t : accuracy_thresholds_m)
        if (std::isnan(t)) throw Error("host::eval::map_metrics: an accuracy threshold is NaN");
    MapMetrics r;
    r.constructed_edges = static_cast<int64_t>(matching.constructed.size());
    r.ground_truth_edges = static_cast<int64_t>(matching.ground_truth.size());
    r.matched = static_cast<int64_t>(matching.matches.size());
    r.candidate_pairs = matching.candidate_pairs;

    double cost_sum_m = 0.0;
    std::array<double, kNumClasses> class_cost_m{};
    for (const Edge& g : matching.ground_truth)
        ++r.per_class[static_cast<size_t>(idx(g.lane_class))].ground_truth_edges;
    for (const EdgeMatch& m : matching.matches) {
        const Edge& g = matching.ground_truth[static_cast<size_t>(m.ground_truth)];
        const Edge& c = matching.constructed[static_cast<size_t>(m.constructed)];
        cost_sum_m += m.cost_m;
        r.reversed_matches += m.reversed ? 1 : 0;
        const auto gi = static_cast<size_t>(idx(g.lane_class));
        ++r.per_class[gi].matched;
        class_cost_m[gi] += m.cost_m;
        ++r.confusion[gi][static_cast<size_t>(idx(c.lane_class))];
    }
    r.coverage_pct = pct(r.matched, r.ground_truth_edges);
    r.mean_vertex_distance_m = r.matched > 0 ? cost_sum_m / static_cast<double>(r.matched) : kNaN;
    r.matched_constructed_pct = pct(r.matched, r.constructed_edges);

    for (double theta_m : accuracy_thresholds_m) {
        AccuracyAt a;
        a.theta_m = theta_m;
        for (const EdgeMatch& m : matching.matches) a.matched_below += m.cost_m < theta_m ? 1 : 0;
        a.accuracy_pct = pct(a.matched_below, r.ground_truth_edges);
        a.accuracy_of_matched_pct = pct(a.matched_below, r.matched);
        r.accuracy.push_back(a);
    }

    int64_t diagonal = 0;
    for (size_t g = 0; g < kNumClasses; ++g) {
        ClassMapMetrics& pc = r.per_class[g];
        pc.coverage_pct = pct(pc.matched, pc.ground_truth_edges);
        pc.mean_vertex_distance_m = pc.matched > 0 ? class_cost_m[g] / static_cast<double>(pc.matched) : kNaN;
        int64_t row = 0;
        for (size_t c = 0; c < kNumClasses; ++c) row += r.confusion[g][c];
        r.type_accuracy_pct[g] = pct(r.confusion[g][g], row);
        diagonal += r.confusion[g][g];
    }
    r.type_accuracy_total_pct = pct(diagonal, r.matched);
    precision_metrics(matching, r);
    return r;
}

MapMetrics map_metrics(std::span<const EvalPolyline> constructed, std::span<const EvalPolyline> ground_truth,
                       const EvalOptions& options) {
    return map_metrics(match_edges(constructed, ground_truth, options), options.accuracy_thresholds_m);
}

}  // namespace host::eval
