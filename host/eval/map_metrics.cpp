// C_m, A_m(theta), D_v and the class confusion of matched edges (docs/METRICS.md "Map metrics").
#include "host/eval/map_metrics.h"

#include <cmath>
#include <limits>

#include "host/eval/error.h"

namespace host::eval {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double pct(int64_t num, int64_t den) {
    return den > 0 ? 100.0 * static_cast<double>(num) / static_cast<double>(den) : kNaN;
}

int idx(LaneClass c) { return static_cast<int>(c); }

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
    return r;
}

MapMetrics map_metrics(std::span<const EvalPolyline> constructed, std::span<const EvalPolyline> ground_truth,
                       const EvalOptions& options) {
    return map_metrics(match_edges(constructed, ground_truth, options), options.accuracy_thresholds_m);
}

}  // namespace host::eval
