// The metrics on a real Argoverse 2 map (Pittsburgh, 183 lanes) against edited copies of itself.
#include <gtest/gtest.h>

#include <filesystem>

#include "host/eval/report.h"
#include "host/hdmap/io.h"

using namespace host::eval;

namespace {

const std::string kPit =
    std::string(SIO_SHARED_DIR) +
    "/data/hdmaps/argoverse2/log_map_archive_7fab2350-7eaf-3b7e-a39d-6937a4c1bede____PIT_city_47896.json";

}  // namespace

TEST(RealMap, ArgoversePittsburghAgainstEditedCopies) {
    if (!std::filesystem::exists(kPit)) GTEST_SKIP() << "needs ../shared/data/hdmaps/argoverse2: absent";
    const host::hdmap::Map gt = host::hdmap::read_argoverse2(kPit);
    const std::vector<EvalPolyline> truth = lane_polylines(gt);
    ASSERT_GT(truth.size(), 50u);

    // Itself: perfect on every metric.
    const Report self = evaluate_maps(gt, gt);
    ASSERT_TRUE(self.map);
    EXPECT_GT(self.map->ground_truth_edges, 100);
    EXPECT_DOUBLE_EQ(self.map->coverage_pct, 100.0);
    EXPECT_NEAR(self.map->mean_vertex_distance_m, 0.0, 1e-9);
    EXPECT_DOUBLE_EQ(self.map->type_accuracy_total_pct, 100.0);
    EXPECT_DOUBLE_EQ(self.map->precision.edge_precision_pct, 100.0);
    EXPECT_DOUBLE_EQ(self.map->precision.edge_f_score_pct, 100.0);
    EXPECT_DOUBLE_EQ(self.map->precision.length_ratio, 1.0);
    EXPECT_DOUBLE_EQ(self.map->precision.fragmentation, 1.0);
    EXPECT_EQ(self.map->precision.constructed_lines, self.map->precision.ground_truth_lines);
    for (const ChamferAt& at : self.chamfer) {
        EXPECT_DOUBLE_EQ(at.total.precision(), 1.0);
        EXPECT_DOUBLE_EQ(at.total.recall(), 1.0);
    }

    // Shifted 0.3 m east. Equal pieces: every edge pairs with its own original at exactly 0.3 m. Anchored: each
    // ground-truth vertex is at most 0.3 m from the moved line (its moved copy lies on it), less across lines
    // that do not run north-south.
    std::vector<EvalPolyline> moved = truth;
    for (EvalPolyline& p : moved)
        for (Eigen::Vector2d& q : p.points_local) q.x() += 0.3;
    EvalOptions equal;
    equal.split = EdgeSplit::kEqualPieces;
    const MapMetrics shifted = map_metrics(moved, truth, equal);
    EXPECT_DOUBLE_EQ(shifted.coverage_pct, 100.0);
    EXPECT_NEAR(shifted.mean_vertex_distance_m, 0.3, 1e-9);
    EXPECT_DOUBLE_EQ(shifted.accuracy[0].accuracy_pct, 0.0);
    EXPECT_DOUBLE_EQ(shifted.accuracy[1].accuracy_pct, 100.0);
    const MapMetrics across = map_metrics(moved, truth, EvalOptions{});
    EXPECT_GE(across.coverage_pct, 99.0);
    EXPECT_LE(across.mean_vertex_distance_m, 0.3 + 1e-9);
    EXPECT_DOUBLE_EQ(across.accuracy[1].accuracy_pct, across.coverage_pct);

    // Every third line dropped: coverage falls by exactly their share of the ground-truth edges.
    std::vector<EvalPolyline> kept;
    for (size_t i = 0; i < truth.size(); ++i)
        if (i % 3 != 0) kept.push_back(truth[i]);
    const MapMetrics dropped = map_metrics(kept, truth, EvalOptions{});
    const double kept_edges = static_cast<double>(split_into_edges(kept, 5.0).size());
    EXPECT_NEAR(dropped.coverage_pct, 100.0 * kept_edges / static_cast<double>(dropped.ground_truth_edges), 1e-9);
    EXPECT_NEAR(dropped.mean_vertex_distance_m, 0.0, 1e-9);
    // The lines kept are exact copies: precision 100 %, one piece each, and their share of the length.
    EXPECT_DOUBLE_EQ(dropped.precision.edge_precision_pct, 100.0);
    EXPECT_DOUBLE_EQ(dropped.precision.fragmentation, 1.0);
    EXPECT_NEAR(dropped.precision.length_ratio,
                dropped.precision.constructed_length_m / self.map->precision.ground_truth_length_m, 1e-12);
    EXPECT_GT(dropped.precision.length_ratio, 0.5);  // about 2 / 3 of the lines kept
    EXPECT_LT(dropped.precision.length_ratio, 0.8);

    // Through the report renderings too.
    EXPECT_EQ(to_json(self)["map"]["coverage_pct"], 100.0);
    EXPECT_NE(to_markdown(self).find("| C_m | 100.00 % | |"), std::string::npos);
}
