// Edge precision, edge F-score, length ratio, fragmentation and median line length (docs/METRICS.md
// "Precision, length and fragmentation"), on hand-made maps whose answers are worked out in the comments.
#include <gtest/gtest.h>

#include <cmath>

#include "host/eval/error.h"
#include "host/eval/map_metrics.h"
#include "test_maps.h"

using namespace host::eval;
using eval_test::line;

namespace {

constexpr double kTol = 1e-12;
constexpr size_t kWB = 0, kWS = 1, kY = 2;  // per-class slots: white broken, white solid, yellow

MapMetrics metrics(const std::vector<EvalPolyline>& c, const std::vector<EvalPolyline>& g, EvalOptions o = {}) {
    return map_metrics(c, g, o);
}

double polyline_length(const EvalPolyline& p) {
    double sum = 0.0;
    for (size_t i = 1; i < p.points_local.size(); ++i) sum += (p.points_local[i] - p.points_local[i - 1]).norm();
    return sum;
}

}  // namespace

TEST(Precision, LineDrawnTwice) {
    // The copy 0.3 m off gets no anchor (the 0.1 m copy is nearer to every ground-truth vertex), so it is cut
    // into 4 equal pieces of its own; each ground-truth edge prefers the 0.1 m copy: 4 of 8 constructed edges
    // match.
    const std::vector<EvalPolyline> gt = {line({0, 0}, {20, 0})};
    const std::vector<EvalPolyline> built = {line({0, 0.1}, {20, 0.1}), line({0, 0.3}, {20, 0.3})};
    const MapMetrics m = metrics(built, gt);
    const PrecisionMetrics& p = m.precision;
    EXPECT_EQ(p.constructed_edges, 8);
    EXPECT_EQ(p.matched_constructed_edges, 4);
    EXPECT_DOUBLE_EQ(m.coverage_pct, 100.0);
    EXPECT_DOUBLE_EQ(p.edge_precision_pct, 50.0);
    EXPECT_DOUBLE_EQ(p.edge_precision_pct, m.matched_constructed_pct);
    EXPECT_NEAR(p.edge_f_score_pct, 2.0 * 100.0 * 50.0 / 150.0, kTol);  // 66.67 %
    EXPECT_EQ(p.constructed_lines, 2);
    EXPECT_EQ(p.ground_truth_lines, 1);
    EXPECT_NEAR(p.constructed_length_m, 40.0, kTol);
    EXPECT_NEAR(p.ground_truth_length_m, 20.0, kTol);
    EXPECT_NEAR(p.length_ratio, 2.0, kTol);
    EXPECT_EQ(p.matched_ground_truth_lines, 1);
    EXPECT_DOUBLE_EQ(p.fragmentation, 1.0);  // only one of the copies is matched
    EXPECT_NEAR(p.median_constructed_length_m, 20.0, kTol);
    // Everything is white broken: that class equals the total, the others have nothing.
    EXPECT_DOUBLE_EQ(m.precision_per_class[kWB].edge_precision_pct, 50.0);
    EXPECT_NEAR(m.precision_per_class[kWB].length_ratio, 2.0, kTol);
    for (const size_t k : {kWS, kY}) {
        const PrecisionMetrics& c = m.precision_per_class[k];
        EXPECT_TRUE(std::isnan(c.edge_precision_pct));
        EXPECT_TRUE(std::isnan(c.edge_f_score_pct));
        EXPECT_TRUE(std::isnan(c.length_ratio));
        EXPECT_TRUE(std::isnan(c.fragmentation));
        EXPECT_TRUE(std::isnan(c.median_constructed_length_m));
    }
}

TEST(Precision, LineDrawnInThreePieces) {
    // Pieces of 5, 10 and 15 m ending at ground-truth vertices: cut at x = 10, 20 and 25 -> 1 + 2 + 3 edges,
    // each matched at 0.2 m.
    const std::vector<EvalPolyline> gt = {line({0, 0}, {30, 0})};
    const std::vector<EvalPolyline> built = {line({0, 0.2}, {5, 0.2}), line({5, 0.2}, {15, 0.2}),
                                             line({15, 0.2}, {30, 0.2})};
    const MapMetrics m = metrics(built, gt);
    const PrecisionMetrics& p = m.precision;
    EXPECT_EQ(p.constructed_edges, 6);
    EXPECT_EQ(p.matched_constructed_edges, 6);
    EXPECT_DOUBLE_EQ(p.edge_precision_pct, 100.0);
    EXPECT_DOUBLE_EQ(p.edge_f_score_pct, 100.0);
    EXPECT_NEAR(p.length_ratio, 1.0, kTol);
    EXPECT_EQ(p.constructed_lines, 3);
    EXPECT_DOUBLE_EQ(p.fragmentation, 3.0);
    EXPECT_NEAR(p.median_constructed_length_m, 10.0, kTol);
    // The same line in one piece: fragmentation 1.
    const std::vector<EvalPolyline> whole = {line({0, 0.2}, {30, 0.2})};
    EXPECT_DOUBLE_EQ(metrics(whole, gt).precision.fragmentation, 1.0);
}

// docs/METRICS.md, example 7.
TEST(Precision, WorkedExampleFragmentsAndDuplicates) {
    const std::vector<EvalPolyline> gt = {line({0, 0}, {30, 0}, LaneClass::kWhiteBroken),     // A: 6 edges
                                          line({0, 3.5}, {10, 3.5}, LaneClass::kWhiteSolid),  // B: 2 edges
                                          line({0, 7}, {20, 7}, LaneClass::kYellow)};         // C: 4 edges, unmapped
    const std::vector<EvalPolyline> built = {
        line({0, 0.2}, {5, 0.2}),
        line({5, 0.2}, {15, 0.2}),
        line({15, 0.2}, {30, 0.2}),                         // A in 3 pieces: 6 edges
        line({0, 3.6}, {10, 3.6}, LaneClass::kWhiteSolid),  // B: 2 edges, matched at 0.1 m
        line({2, 3.8}, {10, 3.8}, LaneClass::kWhiteSolid),  // B again, shorter: 2 unmatched edges of 4 m
    };
    const MapMetrics m = metrics(built, gt);
    ASSERT_EQ(m.matched, 8);
    const PrecisionMetrics &wb = m.precision_per_class[kWB], &ws = m.precision_per_class[kWS],
                           &y = m.precision_per_class[kY], &t = m.precision;
    EXPECT_DOUBLE_EQ(wb.edge_precision_pct, 100.0);
    EXPECT_DOUBLE_EQ(ws.edge_precision_pct, 50.0);
    EXPECT_TRUE(std::isnan(y.edge_precision_pct));
    EXPECT_DOUBLE_EQ(t.edge_precision_pct, 80.0);  // 8 / 10

    EXPECT_DOUBLE_EQ(wb.edge_f_score_pct, 100.0);
    EXPECT_NEAR(ws.edge_f_score_pct, 200.0 / 3.0, kTol);  // C_m 100 %, P 50 %
    EXPECT_DOUBLE_EQ(y.edge_f_score_pct, 0.0);            // C_m 0 %, P undefined -> 0
    EXPECT_NEAR(t.edge_f_score_pct, 800.0 / 11.0, kTol);  // C_m 8 / 12, P 8 / 10: 2 (2/3)(4/5) / (22/15) = 8 / 11

    EXPECT_NEAR(wb.length_ratio, 1.0, kTol);
    EXPECT_NEAR(ws.length_ratio, 1.8, kTol);  // (10 + 8) / 10
    EXPECT_DOUBLE_EQ(y.length_ratio, 0.0);
    EXPECT_NEAR(t.length_ratio, 0.8, kTol);  // 48 / 60

    EXPECT_DOUBLE_EQ(wb.fragmentation, 3.0);
    EXPECT_DOUBLE_EQ(ws.fragmentation, 1.0);
    EXPECT_TRUE(std::isnan(y.fragmentation));  // C has no match: left out, not counted as 0
    EXPECT_NEAR(t.fragmentation, 2.5, kTol);   // (30 x 3 + 10 x 1) / (30 + 10); unweighted it would be 2
    EXPECT_EQ(t.matched_ground_truth_lines, 2);
    EXPECT_EQ(y.ground_truth_lines, 1);
    EXPECT_EQ(y.matched_ground_truth_lines, 0);

    EXPECT_NEAR(wb.median_constructed_length_m, 10.0, kTol);  // 5, 10, 15
    EXPECT_NEAR(ws.median_constructed_length_m, 9.0, kTol);   // 8, 10: the mean of the middle two
    EXPECT_NEAR(t.median_constructed_length_m, 10.0, kTol);   // 5, 8, 10, 10, 15
}

TEST(Precision, ClassesOfCrossClassMatches) {
    // A white broken line drawn as a yellow half and a white solid half: matched class-agnostically, each
    // figure goes to the class of the line it measures.
    const std::vector<EvalPolyline> gt = {line({0, 0}, {20, 0})};
    const std::vector<EvalPolyline> built = {line({0, 0.1}, {10, 0.1}, LaneClass::kYellow),
                                             line({10, 0.1}, {20, 0.1}, LaneClass::kWhiteSolid)};
    MapMetrics m = metrics(built, gt);
    EXPECT_EQ(m.matched, 4);
    EXPECT_TRUE(std::isnan(m.precision_per_class[kWB].edge_precision_pct));  // no white broken constructed
    EXPECT_DOUBLE_EQ(m.precision_per_class[kY].edge_precision_pct, 100.0);
    EXPECT_DOUBLE_EQ(m.precision_per_class[kWS].edge_precision_pct, 100.0);
    EXPECT_DOUBLE_EQ(m.precision_per_class[kWB].fragmentation, 2.0);  // by the ground truth's class
    EXPECT_TRUE(std::isnan(m.precision_per_class[kY].fragmentation));
    EXPECT_DOUBLE_EQ(m.precision_per_class[kWB].length_ratio, 0.0);
    EXPECT_TRUE(std::isnan(m.precision_per_class[kY].length_ratio));     // 10 m over no yellow truth
    EXPECT_DOUBLE_EQ(m.precision_per_class[kWB].edge_f_score_pct, 0.0);  // C_m 100 %, P undefined -> 0
    EXPECT_DOUBLE_EQ(m.precision_per_class[kY].edge_f_score_pct, 0.0);   // C_m undefined, P 100 %
    EXPECT_DOUBLE_EQ(m.precision.edge_f_score_pct, 100.0);
    EXPECT_DOUBLE_EQ(m.precision.fragmentation, 2.0);
    // Class-aware, nothing may match.
    EvalOptions aware;
    aware.class_aware = true;
    m = metrics(built, gt, aware);
    EXPECT_DOUBLE_EQ(m.precision.edge_precision_pct, 0.0);
    EXPECT_DOUBLE_EQ(m.precision.edge_f_score_pct, 0.0);
    EXPECT_TRUE(std::isnan(m.precision.fragmentation));
    EXPECT_NEAR(m.precision.length_ratio, 1.0, kTol);  // lengths do not depend on the matching
}

TEST(Precision, LengthsAreAlongThePolylinesNotTheChords) {
    // A quarter circle of radius 20 m (90 one-degree segments) cut into 6 chords: the chords are shorter.
    const std::vector<EvalPolyline> gt = {eval_test::arc({0, 0}, 20.0, LaneClass::kWhiteSolid)};
    const MapMetrics m = metrics(gt, gt);
    const double exact = polyline_length(gt[0]);
    EXPECT_NEAR(m.precision.ground_truth_length_m, exact, 1e-9);
    EXPECT_NEAR(m.precision.constructed_length_m, exact, 1e-9);
    EXPECT_DOUBLE_EQ(m.precision.length_ratio, 1.0);
    double chords = 0.0;
    for (const Edge& e : split_into_edges(gt, 5.0)) chords += (e.end_local - e.start_local).norm();
    EXPECT_LT(chords, exact - 0.01);
    // A longer constructed line: the ratio is the ratio of lengths.
    const std::vector<EvalPolyline> longer = {eval_test::arc({0, 0}, 20.3, LaneClass::kWhiteSolid)};
    EXPECT_NEAR(metrics(longer, gt).precision.length_ratio, 20.3 / 20.0, 1e-9);
}

TEST(Precision, ZeroDenominatorsAreNaN) {
    const std::vector<EvalPolyline> none;
    const std::vector<EvalPolyline> map = {line({0, 0}, {10, 0}), line({0, 3.5}, {30, 3.5})};
    // Nothing constructed: no precision, but F = 0 (C_m = 0), and the map has none of the truth's length.
    MapMetrics m = metrics(none, map);
    EXPECT_TRUE(std::isnan(m.precision.edge_precision_pct));
    EXPECT_DOUBLE_EQ(m.precision.edge_f_score_pct, 0.0);
    EXPECT_DOUBLE_EQ(m.precision.length_ratio, 0.0);
    EXPECT_TRUE(std::isnan(m.precision.fragmentation));
    EXPECT_TRUE(std::isnan(m.precision.median_constructed_length_m));
    EXPECT_EQ(m.precision.ground_truth_lines, 2);
    // No ground truth: nothing matched, C_m undefined.
    m = metrics(map, none);
    EXPECT_DOUBLE_EQ(m.precision.edge_precision_pct, 0.0);
    EXPECT_DOUBLE_EQ(m.precision.edge_f_score_pct, 0.0);
    EXPECT_TRUE(std::isnan(m.precision.length_ratio));
    EXPECT_TRUE(std::isnan(m.precision.fragmentation));
    EXPECT_NEAR(m.precision.median_constructed_length_m, 20.0, kTol);  // 10 and 30 m
    // Neither: every ratio undefined.
    m = metrics(none, none);
    EXPECT_TRUE(std::isnan(m.precision.edge_precision_pct));
    EXPECT_TRUE(std::isnan(m.precision.edge_f_score_pct));
    EXPECT_TRUE(std::isnan(m.precision.length_ratio));
    EXPECT_TRUE(std::isnan(m.precision.fragmentation));
    EXPECT_TRUE(std::isnan(m.precision.median_constructed_length_m));
    // Lines too short to give an edge are not lines.
    const std::vector<EvalPolyline> dot = {EvalPolyline{{{1, 1}, {1, 1}}, LaneClass::kYellow}};
    m = metrics(dot, map);
    EXPECT_EQ(m.precision.constructed_lines, 0);
    EXPECT_TRUE(std::isnan(m.precision.median_constructed_length_m));
}

TEST(Precision, LinesOfEdgesPassedDirectly) {
    // Edges given by the caller: a line is an Edge::polyline value (in any order), its length the sum of its
    // edges', its class its first edge's.
    const auto edge = [](Eigen::Vector2d s, Eigen::Vector2d e, int32_t polyline, LaneClass cls) {
        return Edge{s, e, cls, polyline, 0};
    };
    const std::vector<Edge> gt = {edge({0, 0}, {5, 0}, 4, LaneClass::kYellow),
                                  edge({5, 0}, {10, 0}, 4, LaneClass::kYellow)};
    const std::vector<Edge> built = {edge({5, 0.1}, {10, 0.1}, 9, LaneClass::kYellow),
                                     edge({0, 0.1}, {5, 0.1}, 2, LaneClass::kYellow),
                                     edge({0, 9}, {3, 9}, 9, LaneClass::kYellow)};
    const EdgeMatching match = match_edges(built, gt, EvalOptions{});
    ASSERT_EQ(match.constructed_lines.size(), 2u);
    EXPECT_EQ(match.constructed_lines[0].polyline, 2);
    EXPECT_EQ(match.constructed_lines[1].polyline, 9);
    EXPECT_NEAR(match.constructed_lines[1].length_m, 8.0, kTol);
    ASSERT_EQ(match.ground_truth_lines.size(), 1u);
    EXPECT_NEAR(match.ground_truth_lines[0].length_m, 10.0, kTol);
    const std::vector<double> thresholds = {0.5};
    MapMetrics m = map_metrics(match, thresholds);
    EXPECT_NEAR(m.precision.edge_precision_pct, 200.0 / 3.0, kTol);
    EXPECT_NEAR(m.precision.length_ratio, 1.3, kTol);                               // 13 / 10
    EXPECT_DOUBLE_EQ(m.precision.fragmentation, 2.0);                               // lines 2 and 9
    EXPECT_NEAR(m.precision_per_class[kY].median_constructed_length_m, 6.5, kTol);  // 5 and 8
    // An EdgeMatching put together without its lines: they are taken from its edges.
    EdgeMatching bare = match;
    bare.constructed_lines.clear();
    bare.ground_truth_lines.clear();
    m = map_metrics(bare, thresholds);
    EXPECT_DOUBLE_EQ(m.precision.fragmentation, 2.0);
    EXPECT_NEAR(m.precision.length_ratio, 1.3, kTol);
    // Lines that do not cover a matched ground-truth edge's polyline are an error, not a silent 0.
    EdgeMatching wrong = match;
    wrong.ground_truth_lines[0].polyline = 5;
    EXPECT_THROW(map_metrics(wrong, thresholds), Error);
}
