#pragma once
// The paper's three vector-map metrics (map coverage C_m, map accuracy A_m(theta), mean vertex distance D_v)
// and the per-type accuracy of matched edges. Both maps are cut into edges of about edge_length_m; constructed
// edges are matched one-to-one to ground-truth edges by an exact maximum-weight assignment over the pairs
// whose cost (the mean distance of their end vertices) is below gate_m. Every choice the paper leaves open is
// an EvalOptions field and is written down, with worked examples, in docs/METRICS.md.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "host/hdmap/map.h"

namespace host::eval {

using hdmap::LaneClass;
inline constexpr int kNumClasses = hdmap::kNumLaneClasses;

// "white_broken", "white_solid", "yellow".
std::string_view lane_class_name(LaneClass cls);

// One lane line of a map, in the map's local metric frame.
struct EvalPolyline {
    std::vector<Eigen::Vector2d> points_local;
    LaneClass lane_class = LaneClass::kWhiteBroken;
};

// The boundaries of a map that have a lane class (white broken, white solid, any yellow); boundaries of type
// none, curb or unknown are not lane lines and are left out.
std::vector<EvalPolyline> lane_polylines(const hdmap::Map& map);

// How a matching trades the number of matched pairs against their cost (docs/METRICS.md "Matching").
enum class MatchObjective {
    // weight = gate - cost: minimises sum(cost of matched pairs) + gate * (unmatched ground-truth edges).
    // A pair is only worth matching when it is closer than leaving its ground-truth edge unmatched.
    kMissPenalty,
    // weight = B - cost with B = gate * (min(#constructed, #ground truth) + 1): first the largest number of
    // pairs, then among those the smallest total cost.
    kMaxCardinality,
};

// How constructed lines are cut into edges (ground-truth lines are always cut into equal pieces).
enum class EdgeSplit {
    // Where the ground-truth vertices within the gate project onto the line (docs/METRICS.md "Anchored
    // edges"), equal pieces elsewhere: a line that is right across the road but longer, shorter or jagged
    // still has its vertices opposite the ground truth's.
    kAnchored,
    // Equal pieces, independently of the ground truth, like the ground truth itself.
    kEqualPieces,
};

struct EvalOptions {
    double edge_length_m = 5.0;  // a polyline of length L becomes max(1, round(L / edge_length_m)) equal edges
    EdgeSplit split = EdgeSplit::kAnchored;  // how the constructed lines are cut
    double gate_m = 2.0;                     // pairs with cost >= gate_m never match
    bool class_aware = false;                // true: only edges of the same lane class may match
    bool orientation_free = true;            // true: an edge's cost is the better of its two orientations
    MatchObjective objective = MatchObjective::kMissPenalty;
    std::vector<double> accuracy_thresholds_m = {0.25, 1.0, 1.5};  // the paper's A_m(theta) columns
    std::vector<double> chamfer_thresholds_m = {0.5, 1.0, 1.5};    // MapTR's Chamfer thresholds
    double chamfer_step_m = 0.25;  // arc-length step at which polylines are sampled for the Chamfer scores
};

// Throws host::eval::Error naming the bad field.
void validate(const EvalOptions& options);

// A straight piece of a polyline between two resampled vertices.
struct Edge {
    Eigen::Vector2d start_local = Eigen::Vector2d::Zero();
    Eigen::Vector2d end_local = Eigen::Vector2d::Zero();
    LaneClass lane_class = LaneClass::kWhiteBroken;
    int32_t polyline = 0;  // index of its polyline in the input
    int32_t piece = 0;     // 0 .. pieces-1 along the polyline's point order
};

// Each polyline of positive length cut into n = max(1, round(L / edge_length_m)) edges of length L / n by arc
// length (the vertices lie on the polyline; corners between them are cut). Consecutive duplicate points are
// ignored; polylines shorter than 1e-9 m give no edge. Throws on a non-finite point or edge_length_m <= 0.
std::vector<Edge> split_into_edges(std::span<const EvalPolyline> polylines, double edge_length_m);

// The constructed polylines cut at the arc positions of the projections of ground-truth edge vertices lying
// within gate_m of them (of the same class when class_aware); cuts closer than edge_length_m / 4 to the
// previous cut or to the line's end are dropped; stretches longer than 1.5 edge_length_m between cuts are cut
// into max(1, round(length / edge_length_m)) equal pieces. Throws on a non-finite point.
std::vector<Edge> split_anchored(std::span<const EvalPolyline> constructed, std::span<const Edge> ground_truth,
                                 const EvalOptions& options);

// The mean of the distances between corresponding end vertices: (|s_c - s_g| + |e_c - e_g|) / 2, or with
// orientation_free the smaller of that and the reversed (|s_c - e_g| + |e_c - s_g|) / 2. *reversed (when
// given) is set when the reversed orientation was strictly smaller.
double edge_cost_m(const Edge& constructed, const Edge& ground_truth, bool orientation_free, bool* reversed = nullptr);

struct EdgeMatch {
    int32_t constructed = 0;   // index into EdgeMatching::constructed
    int32_t ground_truth = 0;  // index into EdgeMatching::ground_truth
    double cost_m = 0.0;
    bool reversed = false;  // matched in the reversed orientation
};

// One line of a map that gave at least one edge. The length ratio and fragmentation are about lines, not
// edges, so the matching carries them.
struct EdgeLine {
    int32_t polyline = 0;  // Edge::polyline of its edges
    LaneClass lane_class = LaneClass::kWhiteBroken;
    double length_m = 0.0;  // along the polyline when matched from polylines; the sum of its edges' from edges
};

struct EdgeMatching {
    std::vector<Edge> constructed;
    std::vector<Edge> ground_truth;
    std::vector<EdgeMatch> matches;            // one-to-one, every cost < gate_m, sorted by constructed index
    int64_t candidate_pairs = 0;               // pairs within the gate (the assignment's nonzero weights)
    std::vector<EdgeLine> constructed_lines;   // one per distinct Edge::polyline, sorted by it
    std::vector<EdgeLine> ground_truth_lines;  // the same for the ground truth
};

// Splits both maps into edges (the constructed one as options.split says) and matches them
// (host::mapper::max_weight_assignment, exact per connected component). Candidate pairs are found through a grid of
// edge midpoints: the distance of two midpoints never exceeds the cost, so no pair within the gate is missed.
// The lines' lengths are the polylines' exact arc lengths (edges are chords: their sum cuts the corners).
EdgeMatching match_edges(std::span<const EvalPolyline> constructed, std::span<const EvalPolyline> ground_truth,
                         const EvalOptions& options);
// The same on edges already cut (tests, or callers with their own edges). A line is the set of edges with one
// Edge::polyline; its length is the sum of their lengths, its class that of the first of them.
EdgeMatching match_edges(std::vector<Edge> constructed, std::vector<Edge> ground_truth, const EvalOptions& options);

// A_m(theta) for any theta: ground-truth edges matched with cost < theta_m, in percent of all ground-truth
// edges (NaN when there are none).
double map_accuracy_pct(const EdgeMatching& matching, double theta_m);

struct AccuracyAt {
    double theta_m = 0.0;
    int64_t matched_below = 0;             // matched pairs with cost < theta_m
    double accuracy_pct = 0.0;             // A_m(theta): matched_below / ground-truth edges
    double accuracy_of_matched_pct = 0.0;  // matched_below / matched pairs (the reading the paper's tables fit)
};

// Metrics restricted to the ground-truth edges of one class (their matches may be of any class).
struct ClassMapMetrics {
    int64_t ground_truth_edges = 0;
    int64_t matched = 0;
    double coverage_pct = 0.0;
    double mean_vertex_distance_m = 0.0;
};

// The precision side of one lane class or of the whole map: how much of the constructed map is right, how much
// of it there is, and in how many pieces it covers the truth (docs/METRICS.md "Precision, length and
// fragmentation"). Per class, constructed figures go by the constructed line's class and ground-truth figures by
// the ground-truth line's class; a match may join two classes unless class_aware.
struct PrecisionMetrics {
    int64_t constructed_edges = 0;
    int64_t matched_constructed_edges = 0;  // constructed edges in a matched pair
    double edge_precision_pct = 0.0;        // matched_constructed_edges / constructed_edges
    double edge_f_score_pct = 0.0;          // harmonic mean of C_m and edge precision (an undefined side = 0)
    int64_t constructed_lines = 0;          // lines with at least one edge
    int64_t ground_truth_lines = 0;
    double constructed_length_m = 0.0;
    double ground_truth_length_m = 0.0;
    double length_ratio = 0.0;               // constructed_length_m / ground_truth_length_m
    int64_t matched_ground_truth_lines = 0;  // ground-truth lines with at least one matched edge
    // Over the matched ground-truth lines, weighted by their length: the number of distinct constructed lines
    // matched to each (1 = drawn in one piece).
    double fragmentation = 0.0;
    double median_constructed_length_m = 0.0;  // of the constructed lines
};

struct MapMetrics {
    int64_t constructed_edges = 0;
    int64_t ground_truth_edges = 0;
    int64_t matched = 0;           // |M|: the number of matched pairs
    int64_t reversed_matches = 0;  // of which matched in the reversed orientation
    int64_t candidate_pairs = 0;
    double coverage_pct = 0.0;             // C_m = matched / ground-truth edges
    std::vector<AccuracyAt> accuracy;      // A_m(theta), one per EvalOptions::accuracy_thresholds_m
    double mean_vertex_distance_m = 0.0;   // D_v = mean cost of the matched pairs
    double matched_constructed_pct = 0.0;  // matched / constructed edges (low when the map has spurious lanes)
    std::array<ClassMapMetrics, kNumClasses> per_class{};
    PrecisionMetrics precision;  // whole map; precision.edge_precision_pct == matched_constructed_pct
    std::array<PrecisionMetrics, kNumClasses> precision_per_class{};
    // confusion[g][c]: matched pairs whose ground-truth edge has class g and constructed edge class c.
    std::array<std::array<int64_t, kNumClasses>, kNumClasses> confusion{};
    std::array<double, kNumClasses> type_accuracy_pct{};  // confusion[g][g] / sum_c confusion[g][c]
    double type_accuracy_total_pct = 0.0;                 // trace / all matched pairs
};
// Every ratio with a zero denominator is NaN (rendered "n/a" / null).

MapMetrics map_metrics(const EdgeMatching& matching, std::span<const double> accuracy_thresholds_m);
MapMetrics map_metrics(std::span<const EvalPolyline> constructed, std::span<const EvalPolyline> ground_truth,
                       const EvalOptions& options);

}  // namespace host::eval
