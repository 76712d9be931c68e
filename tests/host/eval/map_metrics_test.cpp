#include "host/eval/map_metrics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <numbers>
#include <random>
#include <set>

#include "host/eval/error.h"
#include "test_maps.h"

using namespace host::eval;
using eval_test::line;

namespace {

constexpr double kTol = 1e-9;

MapMetrics metrics(const std::vector<EvalPolyline>& c, const std::vector<EvalPolyline>& g, EvalOptions o = {}) {
    return map_metrics(c, g, o);
}

Edge edge(Eigen::Vector2d s, Eigen::Vector2d e, LaneClass cls = LaneClass::kWhiteBroken) {
    return Edge{s, e, cls, 0, 0};
}

}  // namespace

TEST(Split, EqualPiecesByRoundedLength) {
    const std::vector<EvalPolyline> p = {line({0, 0}, {12, 0}), line({0, 1}, {13, 1}), line({0, 2}, {2, 2})};
    const std::vector<Edge> e = split_into_edges(p, 5.0);
    ASSERT_EQ(e.size(), 2u + 3u + 1u);
    EXPECT_NEAR((e[0].end_local - Eigen::Vector2d(6, 0)).norm(), 0.0, kTol);           // 12 / 5 = 2.4 -> 2 edges of 6 m
    EXPECT_NEAR((e[2].end_local - Eigen::Vector2d(13.0 / 3.0, 1)).norm(), 0.0, kTol);  // 2.6 -> 3 of 4.33 m
    EXPECT_NEAR((e[5].start_local - Eigen::Vector2d(0, 2)).norm(), 0.0, kTol);         // shorter than 5 m: one edge
    EXPECT_NEAR((e[5].end_local - Eigen::Vector2d(2, 2)).norm(), 0.0, kTol);
    EXPECT_EQ(e[4].polyline, 1);
    EXPECT_EQ(e[4].piece, 2);
}

TEST(Split, VerticesFollowArcLengthAroundCorners) {
    // 3 m east then 4 m north: 7 m; with 2 m edges 7 / 2 = 3.5 rounds to 4 pieces of 1.75 m.
    const EvalPolyline p{{{0, 0}, {3, 0}, {3, 0}, {3, 4}}, LaneClass::kYellow};
    const std::vector<Edge> e = split_into_edges(std::span(&p, 1), 2.0);
    ASSERT_EQ(e.size(), 4u);
    const std::vector<Eigen::Vector2d> want = {{0, 0}, {1.75, 0}, {3, 0.5}, {3, 2.25}, {3, 4}};
    for (size_t k = 0; k < 4; ++k) {
        EXPECT_NEAR((e[k].start_local - want[k]).norm(), 0.0, kTol) << k;
        EXPECT_NEAR((e[k].end_local - want[k + 1]).norm(), 0.0, kTol) << k;
        EXPECT_EQ(e[k].lane_class, LaneClass::kYellow);
    }
    // With 5 m edges 7 / 5 = 1.4 -> one edge whose chord cuts the corner.
    const std::vector<Edge> one = split_into_edges(std::span(&p, 1), 5.0);
    ASSERT_EQ(one.size(), 1u);
    EXPECT_NEAR((one[0].end_local - Eigen::Vector2d(3, 4)).norm(), 0.0, kTol);
}

TEST(Split, DegenerateAndBadInput) {
    const std::vector<EvalPolyline> p = {EvalPolyline{{{1, 1}}, LaneClass::kYellow},
                                         EvalPolyline{{{1, 1}, {1, 1}}, LaneClass::kYellow}, EvalPolyline{}};
    EXPECT_TRUE(split_into_edges(p, 5.0).empty());
    const std::vector<EvalPolyline> nan = {line({0, 0}, {std::nan(""), 0})};
    EXPECT_THROW(split_into_edges(nan, 5.0), Error);
    EXPECT_THROW(split_into_edges(p, 0.0), Error);
    EvalOptions o;
    o.gate_m = -1;
    EXPECT_THROW(validate(o), Error);
    o = {};
    o.accuracy_thresholds_m = {0.5, std::nan("")};
    EXPECT_THROW(metrics(p, p, o), Error);
}

TEST(Split, ReversalGivesTheSameVertices) {
    const EvalPolyline p = eval_test::arc({0, 0}, 17.0, LaneClass::kWhiteSolid);
    EvalPolyline r = p;
    std::reverse(r.points_local.begin(), r.points_local.end());
    const std::vector<Edge> a = split_into_edges(std::span(&p, 1), 5.0), b = split_into_edges(std::span(&r, 1), 5.0);
    ASSERT_EQ(a.size(), b.size());
    for (size_t k = 0; k < a.size(); ++k) {
        EXPECT_NEAR((a[k].start_local - b[b.size() - 1 - k].end_local).norm(), 0.0, 1e-9);
        EXPECT_NEAR((a[k].end_local - b[b.size() - 1 - k].start_local).norm(), 0.0, 1e-9);
    }
}

TEST(Cost, MeanEndpointDistanceWithOrientation) {
    const Edge g = edge({0, 0}, {5, 0});
    bool reversed = true;
    EXPECT_NEAR(edge_cost_m(edge({0, 0.3}, {5, 0.3}), g, true, &reversed), 0.3, kTol);
    EXPECT_FALSE(reversed);
    EXPECT_NEAR(edge_cost_m(edge({5, 0.3}, {0, 0.3}), g, true, &reversed), 0.3, kTol);
    EXPECT_TRUE(reversed);
    EXPECT_NEAR(edge_cost_m(edge({5, 0.3}, {0, 0.3}), g, false, &reversed), std::sqrt(25.09), kTol);
    EXPECT_FALSE(reversed);
    // Along-track offsets count in full: a perfect line that starts 1 m later costs 1 m.
    EXPECT_NEAR(edge_cost_m(edge({1, 0}, {6, 0}), g, true), 1.0, kTol);
    // One vertex off by 0.4 m, the other exact: 0.2 m.
    EXPECT_NEAR(edge_cost_m(edge({0, 0}, {5, 0.4}), g, true), 0.2, kTol);
}

TEST(MapMetrics, IdenticalMapsArePerfect) {
    const auto town = eval_test::town();
    const MapMetrics m = metrics(town, town);
    EXPECT_EQ(m.ground_truth_edges, 8 + 8 + 8 + 6);
    EXPECT_EQ(m.matched, m.ground_truth_edges);
    EXPECT_DOUBLE_EQ(m.coverage_pct, 100.0);
    ASSERT_EQ(m.accuracy.size(), 3u);
    for (const AccuracyAt& a : m.accuracy) EXPECT_DOUBLE_EQ(a.accuracy_pct, 100.0) << a.theta_m;
    EXPECT_DOUBLE_EQ(m.mean_vertex_distance_m, 0.0);
    EXPECT_DOUBLE_EQ(m.matched_constructed_pct, 100.0);
    EXPECT_DOUBLE_EQ(m.type_accuracy_total_pct, 100.0);
    EXPECT_EQ(m.confusion[0][0], 8 + 6);
    EXPECT_EQ(m.confusion[1][1], 8);
    EXPECT_EQ(m.confusion[2][2], 8);
}

TEST(MapMetrics, ShiftOf30cmEqualPieces) {
    // Independent equal pieces move every vertex with the map: D_v is the shift, whatever its direction.
    const auto town = eval_test::town();
    EvalOptions o;
    o.split = EdgeSplit::kEqualPieces;
    for (const Eigen::Vector2d& d : {Eigen::Vector2d(0, 0.3), Eigen::Vector2d(0.18, -0.24), Eigen::Vector2d(-0.3, 0)}) {
        const MapMetrics m = metrics(eval_test::shifted(town, d), town, o);
        EXPECT_DOUBLE_EQ(m.coverage_pct, 100.0);
        EXPECT_NEAR(m.mean_vertex_distance_m, 0.3, 1e-12);
        EXPECT_DOUBLE_EQ(m.accuracy[0].accuracy_pct, 0.0);    // A_m(0.25)
        EXPECT_DOUBLE_EQ(m.accuracy[1].accuracy_pct, 100.0);  // A_m(1.0)
        EXPECT_DOUBLE_EQ(m.accuracy[2].accuracy_pct, 100.0);  // A_m(1.5)
        EXPECT_EQ(m.reversed_matches, 0);
    }
}

TEST(MapMetrics, ShiftOf30cmAcrossAnchored) {
    // Anchored edges measure the distance of each ground-truth vertex to the constructed line: every line
    // moved 0.3 m sideways (the straight ones up, the arc outwards) gives D_v = 0.3 m.
    const auto town = eval_test::town();
    auto moved = town;
    for (size_t i = 0; i < 3; ++i)
        for (Eigen::Vector2d& q : moved[i].points_local) q.y() += 0.3;
    for (Eigen::Vector2d& q : moved[3].points_local)
        q = Eigen::Vector2d(60, 0) + (q - Eigen::Vector2d(60, 0)) * (20.3 / 20.0);
    const MapMetrics m = metrics(moved, town);
    EXPECT_DOUBLE_EQ(m.coverage_pct, 100.0);
    EXPECT_NEAR(m.mean_vertex_distance_m, 0.3, 1e-3);  // the arc's chords sit up to 0.8 mm inside the circle
    EXPECT_DOUBLE_EQ(m.accuracy[0].accuracy_pct, 0.0);
    EXPECT_DOUBLE_EQ(m.accuracy[1].accuracy_pct, 100.0);
    EXPECT_EQ(m.constructed_edges, 30);
}

// docs/METRICS.md, "Worked example: along-track offsets".
TEST(MapMetrics, AnchoredEdgesIgnoreAlongTrackOffsets) {
    const std::vector<EvalPolyline> gt = {line({0, 0}, {100, 0})};
    const std::vector<EvalPolyline> built = {line({3, 0.2}, {97, 0.2})};  // 0.2 m off, 3 m short at each end
    MapMetrics m = metrics(built, gt);
    EXPECT_EQ(m.ground_truth_edges, 20);
    EXPECT_EQ(m.constructed_edges, 20);  // cut at x = 5, 10, ..., 95: [3, 5], 18 edges of 5 m, [95, 97]
    EXPECT_EQ(m.matched, 20);
    EXPECT_DOUBLE_EQ(m.coverage_pct, 100.0);
    const double end_cost = (std::sqrt(9.04) + 0.2) / 2.0;  // [3, 5] against [0, 5]
    EXPECT_NEAR(m.mean_vertex_distance_m, (18 * 0.2 + 2 * end_cost) / 20.0, 1e-12);
    EXPECT_NEAR(m.accuracy[0].accuracy_pct, 90.0, 1e-12);
    EXPECT_NEAR(m.accuracy[2].accuracy_pct, 90.0, 1e-12);
    // Equal pieces: 19 edges of 4.95 m against 20 of 5 m; every vertex is 2 to 3 m from the nearest
    // ground-truth vertex, so nothing is within the 2 m gate.
    EvalOptions o;
    o.split = EdgeSplit::kEqualPieces;
    m = metrics(built, gt, o);
    EXPECT_EQ(m.constructed_edges, 19);
    EXPECT_EQ(m.matched, 0);
}

TEST(MapMetrics, AnchorsCutOnlyTheirNearestLine) {
    // Two lines 1.5 m apart (inside the gate) with vertices out of phase, and a line crossing them.
    const std::vector<EvalPolyline> gt = {line({0, 0}, {40, 0}), line({2.5, 1.5}, {42.5, 1.5}),
                                          line({20, -20}, {20, 20}, LaneClass::kWhiteSolid)};
    MapMetrics m = metrics(gt, gt);
    EXPECT_EQ(m.constructed_edges, m.ground_truth_edges);
    EXPECT_DOUBLE_EQ(m.coverage_pct, 100.0);
    EXPECT_NEAR(m.mean_vertex_distance_m, 0.0, 1e-12);
    // Only the first line mapped: the second line's vertices (1.5 m away, at x = 2.5, 7.5, ...) and the crossing
    // line's are near it, but neither cuts it: the first line is nearer to it everywhere, and the crossing line
    // is rejected by its angle anyway.
    const std::vector<EvalPolyline> one = {gt[0]};
    m = metrics(one, gt);
    EXPECT_EQ(m.per_class[0].ground_truth_edges, 16);
    EXPECT_EQ(m.constructed_edges, 8);  // cut at x = 5, 10, ..., 35 only
    EXPECT_EQ(m.per_class[0].matched, 8);
    EXPECT_NEAR(m.per_class[0].mean_vertex_distance_m, 0.0, 1e-12);
    // Mapped halfway between the two (0.75 m from each): both lines' vertices are nearest, so both cut it.
    const std::vector<EvalPolyline> middle = {line({0, 0.75}, {40, 0.75})};
    m = metrics(middle, gt);
    EXPECT_GT(m.constructed_edges, 8);
}

TEST(MapMetrics, MissingLaneLowersCoverageByItsEdges) {
    const auto town = eval_test::town();
    auto partial = town;
    partial.erase(partial.begin() + 3);  // the 6-edge arc
    MapMetrics m = metrics(partial, town);
    EXPECT_EQ(m.matched, 24);
    EXPECT_NEAR(m.coverage_pct, 100.0 * 24.0 / 30.0, 1e-12);
    EXPECT_NEAR(m.accuracy[0].accuracy_pct, 80.0, 1e-12);
    EXPECT_DOUBLE_EQ(m.mean_vertex_distance_m, 0.0);
    EXPECT_DOUBLE_EQ(m.per_class[0].coverage_pct, 100.0 * 8.0 / 14.0);
    partial.erase(partial.begin());  // and the 8-edge white solid line
    m = metrics(partial, town);
    EXPECT_NEAR(m.coverage_pct, 100.0 * 16.0 / 30.0, 1e-12);
    EXPECT_TRUE(std::isnan(m.per_class[1].mean_vertex_distance_m));
    EXPECT_DOUBLE_EQ(m.per_class[1].coverage_pct, 0.0);
}

TEST(MapMetrics, SpuriousLanesDoNotChangeCoverage) {
    const auto town = eval_test::town();
    auto extra = town;
    extra.push_back(line({0, 100}, {40, 100}));  // far away: 8 unmatched edges
    extra.push_back(line({0, 1.0}, {40, 1.0}));  // 1 m beside a perfectly mapped line: loses to it
    const MapMetrics m = metrics(extra, town);
    EXPECT_DOUBLE_EQ(m.coverage_pct, 100.0);
    EXPECT_DOUBLE_EQ(m.mean_vertex_distance_m, 0.0);
    EXPECT_EQ(m.constructed_edges, 30 + 16);
    EXPECT_NEAR(m.matched_constructed_pct, 100.0 * 30.0 / 46.0, 1e-12);
}

TEST(MapMetrics, ReversedPolylineIsTheSameLine) {
    const auto town = eval_test::town();
    auto rev = town;
    std::reverse(rev[3].points_local.begin(), rev[3].points_local.end());
    std::reverse(rev[0].points_local.begin(), rev[0].points_local.end());
    MapMetrics m = metrics(rev, town);
    EXPECT_DOUBLE_EQ(m.coverage_pct, 100.0);
    EXPECT_NEAR(m.mean_vertex_distance_m, 0.0, 1e-12);
    EXPECT_EQ(m.reversed_matches, 6 + 8);
    EvalOptions equal;
    equal.split = EdgeSplit::kEqualPieces;
    m = metrics(rev, town, equal);
    EXPECT_DOUBLE_EQ(m.coverage_pct, 100.0);
    EXPECT_NEAR(m.mean_vertex_distance_m, 0.0, 1e-12);
    EXPECT_EQ(m.reversed_matches, 6 + 8);
    // Directed matching: a reversed 5 m edge costs 5 m per vertex, beyond the gate.
    EvalOptions directed;
    directed.orientation_free = false;
    m = metrics(rev, town, directed);
    EXPECT_NEAR(m.coverage_pct, 100.0 * 16.0 / 30.0, 1e-12);
    EXPECT_EQ(m.reversed_matches, 0);
}

TEST(MapMetrics, ClassConfusionIsCounted) {
    const auto town = eval_test::town();
    auto wrong = town;
    wrong[2].lane_class = LaneClass::kWhiteSolid;  // the yellow line called white solid
    wrong[3].lane_class = LaneClass::kYellow;      // the white broken arc called yellow
    MapMetrics m = metrics(wrong, town);
    EXPECT_DOUBLE_EQ(m.coverage_pct, 100.0);
    EXPECT_EQ(m.confusion[2][1], 8);
    EXPECT_EQ(m.confusion[0][2], 6);
    EXPECT_EQ(m.confusion[0][0], 8);
    EXPECT_DOUBLE_EQ(m.type_accuracy_pct[2], 0.0);
    EXPECT_NEAR(m.type_accuracy_pct[0], 100.0 * 8.0 / 14.0, 1e-12);
    EXPECT_DOUBLE_EQ(m.type_accuracy_pct[1], 100.0);
    EXPECT_NEAR(m.type_accuracy_total_pct, 100.0 * 16.0 / 30.0, 1e-12);
    EvalOptions aware;
    aware.class_aware = true;
    m = metrics(wrong, town, aware);
    EXPECT_NEAR(m.coverage_pct, 100.0 * 16.0 / 30.0, 1e-12);
    EXPECT_DOUBLE_EQ(m.type_accuracy_total_pct, 100.0);
}

// docs/METRICS.md, "Worked example: a three-line map".
TEST(MapMetrics, WorkedExampleThreeLines) {
    const std::vector<EvalPolyline> gt = {line({0, 0}, {10, 0}, LaneClass::kWhiteBroken),
                                          line({0, 3.5}, {10, 3.5}, LaneClass::kWhiteSolid),
                                          line({0, 7}, {10, 7}, LaneClass::kYellow)};
    const std::vector<EvalPolyline> built = {line({0, 0.1}, {10, 0.1}, LaneClass::kWhiteBroken),
                                             line({10, 4.7}, {0, 4.7}, LaneClass::kYellow),
                                             line({0, 20}, {10, 20}, LaneClass::kWhiteBroken)};
    const MapMetrics m = metrics(built, gt);
    EXPECT_EQ(m.ground_truth_edges, 6);
    EXPECT_EQ(m.constructed_edges, 6);
    EXPECT_EQ(m.matched, 4);
    EXPECT_EQ(m.reversed_matches, 2);
    EXPECT_NEAR(m.coverage_pct, 200.0 / 3.0, 1e-12);
    EXPECT_NEAR(m.accuracy[0].accuracy_pct, 100.0 / 3.0, 1e-12);
    EXPECT_NEAR(m.accuracy[1].accuracy_pct, 100.0 / 3.0, 1e-12);
    EXPECT_NEAR(m.accuracy[2].accuracy_pct, 200.0 / 3.0, 1e-12);
    EXPECT_NEAR(m.accuracy[0].accuracy_of_matched_pct, 50.0, 1e-12);
    EXPECT_NEAR(m.accuracy[2].accuracy_of_matched_pct, 100.0, 1e-12);
    EXPECT_NEAR(m.mean_vertex_distance_m, 0.65, 1e-12);
    EXPECT_NEAR(m.matched_constructed_pct, 200.0 / 3.0, 1e-12);
    EXPECT_NEAR(m.per_class[0].mean_vertex_distance_m, 0.1, 1e-12);
    EXPECT_NEAR(m.per_class[1].mean_vertex_distance_m, 1.2, 1e-12);
    EXPECT_TRUE(std::isnan(m.per_class[2].mean_vertex_distance_m));
    EXPECT_EQ(m.confusion[1][2], 2);
    EXPECT_DOUBLE_EQ(m.type_accuracy_pct[0], 100.0);
    EXPECT_DOUBLE_EQ(m.type_accuracy_pct[1], 0.0);
    EXPECT_TRUE(std::isnan(m.type_accuracy_pct[2]));
    EXPECT_DOUBLE_EQ(m.type_accuracy_total_pct, 50.0);
    // The precision side (precision_test.cpp has more): by constructed class, white broken 2 of 4 edges
    // matched, yellow 2 of 2, white solid has none; the spurious line doubles the white broken length.
    EXPECT_NEAR(m.precision.edge_precision_pct, 200.0 / 3.0, 1e-12);
    EXPECT_NEAR(m.precision.edge_f_score_pct, 200.0 / 3.0, 1e-12);
    EXPECT_DOUBLE_EQ(m.precision_per_class[0].edge_precision_pct, 50.0);
    EXPECT_TRUE(std::isnan(m.precision_per_class[1].edge_precision_pct));
    EXPECT_DOUBLE_EQ(m.precision_per_class[2].edge_precision_pct, 100.0);
    EXPECT_NEAR(m.precision_per_class[0].edge_f_score_pct, 200.0 / 3.0, 1e-12);
    EXPECT_DOUBLE_EQ(m.precision_per_class[1].edge_f_score_pct, 0.0);
    EXPECT_DOUBLE_EQ(m.precision_per_class[2].edge_f_score_pct, 0.0);
    EXPECT_NEAR(m.precision.length_ratio, 1.0, 1e-12);
    EXPECT_NEAR(m.precision_per_class[0].length_ratio, 2.0, 1e-12);
    EXPECT_DOUBLE_EQ(m.precision_per_class[1].length_ratio, 0.0);
    EXPECT_NEAR(m.precision_per_class[2].length_ratio, 1.0, 1e-12);
    EXPECT_DOUBLE_EQ(m.precision.fragmentation, 1.0);
    EXPECT_DOUBLE_EQ(m.precision_per_class[1].fragmentation, 1.0);  // matched by the line called yellow
    EXPECT_TRUE(std::isnan(m.precision_per_class[2].fragmentation));
    EXPECT_NEAR(m.precision.median_constructed_length_m, 10.0, 1e-12);
    // A_m for any theta.
    const EdgeMatching match = match_edges(built, gt, EvalOptions{});
    EXPECT_NEAR(map_accuracy_pct(match, 1.2), 100.0 / 3.0, 1e-12);  // strictly below theta
    EXPECT_NEAR(map_accuracy_pct(match, 1.2000001), 200.0 / 3.0, 1e-12);
    EXPECT_DOUBLE_EQ(map_accuracy_pct(match, 0.1), 0.0);
}

// docs/METRICS.md, "Worked example: the two objectives".
TEST(Matching, ObjectivesDifferOnADuplicate) {
    const std::vector<Edge> gt = {edge({0, 0}, {5, 0}), edge({0, 1.9}, {5, 1.9})};
    const std::vector<Edge> built = {edge({0, 0.1}, {5, 0.1}), edge({0, -1.8}, {5, -1.8})};
    EvalOptions o;
    EdgeMatching m = match_edges(built, gt, o);
    ASSERT_EQ(m.matches.size(), 1u);
    EXPECT_EQ(m.matches[0].constructed, 0);
    EXPECT_EQ(m.matches[0].ground_truth, 0);
    EXPECT_EQ(m.candidate_pairs, 3);
    MapMetrics mm = map_metrics(m, o.accuracy_thresholds_m);
    EXPECT_DOUBLE_EQ(mm.coverage_pct, 50.0);
    EXPECT_NEAR(mm.mean_vertex_distance_m, 0.1, 1e-12);
    o.objective = MatchObjective::kMaxCardinality;
    m = match_edges(built, gt, o);
    ASSERT_EQ(m.matches.size(), 2u);
    mm = map_metrics(m, o.accuracy_thresholds_m);
    EXPECT_DOUBLE_EQ(mm.coverage_pct, 100.0);
    EXPECT_NEAR(mm.mean_vertex_distance_m, 1.8, 1e-12);
}

namespace {

struct Best {
    int pairs = 0;
    double cost = 0.0;
};

// Every partial matching of the gated pairs, by recursion over constructed edges.
void enumerate(const std::vector<std::vector<double>>& cost, double gate, size_t i, std::vector<bool>& used, int pairs,
               double sum, const std::function<void(int, double)>& visit) {
    if (i == cost.size()) {
        visit(pairs, sum);
        return;
    }
    enumerate(cost, gate, i + 1, used, pairs, sum, visit);  // i unmatched
    for (size_t j = 0; j < used.size(); ++j) {
        if (used[j] || !(cost[i][j] < gate)) continue;
        used[j] = true;
        enumerate(cost, gate, i + 1, used, pairs + 1, sum + cost[i][j], visit);
        used[j] = false;
    }
}

}  // namespace

TEST(Matching, OptimalAgainstAllMatchings) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0.0, 3.0);
    int objectives_differ = 0;  // trials where the two objectives give different numbers of pairs
    for (int trial = 0; trial < 300; ++trial) {
        const size_t nc = 1 + trial % 6, ng = 1 + (trial / 6) % 6;
        std::vector<Edge> c, g;
        for (size_t i = 0; i < nc; ++i) c.push_back(edge({u(rng), u(rng)}, {5 + u(rng), u(rng)}));
        for (size_t j = 0; j < ng; ++j) g.push_back(edge({u(rng), u(rng)}, {5 + u(rng), u(rng)}));
        EvalOptions o;
        o.gate_m = 1.5;
        std::vector<std::vector<double>> cost(nc, std::vector<double>(ng));
        for (size_t i = 0; i < nc; ++i)
            for (size_t j = 0; j < ng; ++j) cost[i][j] = edge_cost_m(c[i], g[j], true);
        std::vector<size_t> pairs_by_objective;
        for (const MatchObjective obj : {MatchObjective::kMissPenalty, MatchObjective::kMaxCardinality}) {
            o.objective = obj;
            // Brute force: miss penalty minimises sum(cost) + gate * unmatched; max cardinality is lexicographic.
            double best_penalty = 1e300;
            Best best_card{-1, 0.0};
            std::vector<bool> used(ng, false);
            enumerate(cost, o.gate_m, 0, used, 0, 0.0, [&](int pairs, double sum) {
                best_penalty = std::min(best_penalty, sum + o.gate_m * static_cast<double>(ng - pairs));
                if (pairs > best_card.pairs || (pairs == best_card.pairs && sum < best_card.cost))
                    best_card = {pairs, sum};
            });
            const EdgeMatching m = match_edges(c, g, o);
            std::set<int> cs, gs;
            double sum = 0.0;
            for (const EdgeMatch& p : m.matches) {
                EXPECT_TRUE(cs.insert(p.constructed).second);
                EXPECT_TRUE(gs.insert(p.ground_truth).second);
                EXPECT_LT(p.cost_m, o.gate_m);
                EXPECT_NEAR(p.cost_m, cost[static_cast<size_t>(p.constructed)][static_cast<size_t>(p.ground_truth)],
                            1e-12);
                sum += p.cost_m;
            }
            const int pairs = static_cast<int>(m.matches.size());
            pairs_by_objective.push_back(m.matches.size());
            if (obj == MatchObjective::kMissPenalty) {
                EXPECT_NEAR(sum + o.gate_m * static_cast<double>(ng - static_cast<size_t>(pairs)), best_penalty, 1e-9)
                    << "trial " << trial;
            } else {
                EXPECT_EQ(pairs, best_card.pairs) << "trial " << trial;
                EXPECT_NEAR(sum, best_card.cost, 1e-9) << "trial " << trial;
            }
        }
        objectives_differ += pairs_by_objective[0] != pairs_by_objective[1] ? 1 : 0;
    }
    EXPECT_GT(objectives_differ, 10);
}

TEST(Matching, GridFindsEveryGatedPairAndIsDeterministic) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> pos(-30.0, 30.0), ang(0.0, 2 * std::numbers::pi), len(0.5, 6.0);
    const auto random_edges = [&](int n) {
        std::vector<Edge> e;
        for (int i = 0; i < n; ++i) {
            const Eigen::Vector2d s(pos(rng), pos(rng));
            const double a = ang(rng), l = len(rng);
            e.push_back(edge(s, s + l * Eigen::Vector2d(std::cos(a), std::sin(a)), static_cast<LaneClass>(i % 3)));
        }
        return e;
    };
    const std::vector<Edge> c = random_edges(400), g = random_edges(350);
    for (const bool aware : {false, true}) {
        EvalOptions o;
        o.gate_m = 3.0;
        o.class_aware = aware;
        int64_t brute = 0;
        for (const Edge& a : c)
            for (const Edge& b : g)
                brute += ((!aware || a.lane_class == b.lane_class) && edge_cost_m(a, b, true) < o.gate_m) ? 1 : 0;
        const EdgeMatching m1 = match_edges(c, g, o), m2 = match_edges(c, g, o);
        EXPECT_EQ(m1.candidate_pairs, brute);
        EXPECT_GT(brute, 100);
        ASSERT_EQ(m1.matches.size(), m2.matches.size());
        for (size_t k = 0; k < m1.matches.size(); ++k) {
            EXPECT_EQ(m1.matches[k].constructed, m2.matches[k].constructed);
            EXPECT_EQ(m1.matches[k].ground_truth, m2.matches[k].ground_truth);
        }
    }
}

TEST(MapMetrics, EmptyMaps) {
    const std::vector<EvalPolyline> none;
    const auto town = eval_test::town();
    MapMetrics m = metrics(none, town);
    EXPECT_DOUBLE_EQ(m.coverage_pct, 0.0);
    EXPECT_TRUE(std::isnan(m.mean_vertex_distance_m));
    EXPECT_TRUE(std::isnan(m.matched_constructed_pct));
    m = metrics(town, none);
    EXPECT_TRUE(std::isnan(m.coverage_pct));
    EXPECT_TRUE(std::isnan(m.accuracy[0].accuracy_pct));
    EXPECT_DOUBLE_EQ(m.matched_constructed_pct, 0.0);
}

TEST(MapMetrics, LanePolylinesOfAnHdMap) {
    host::hdmap::Map map;
    using host::hdmap::BoundaryType;
    for (const BoundaryType t : {BoundaryType::kWhiteBroken, BoundaryType::kCurb, BoundaryType::kDoubleYellow,
                                 BoundaryType::kNone, BoundaryType::kWhiteSolid, BoundaryType::kUnknown}) {
        host::hdmap::Boundary b;
        b.type = t;
        b.points_local = {{0, 0}, {10, 0}};
        map.boundaries.push_back(b);
    }
    const std::vector<EvalPolyline> p = lane_polylines(map);
    ASSERT_EQ(p.size(), 3u);
    EXPECT_EQ(p[0].lane_class, LaneClass::kWhiteBroken);
    EXPECT_EQ(p[1].lane_class, LaneClass::kYellow);
    EXPECT_EQ(p[2].lane_class, LaneClass::kWhiteSolid);
}
