#include "host/eval/chamfer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "host/eval/error.h"
#include "test_maps.h"

using namespace host::eval;
using eval_test::line;

TEST(Sample, StepAndEndPoint) {
    const std::vector<Eigen::Vector2d> s = sample_polyline({{0, 0}, {1, 0}}, 0.25);
    ASSERT_EQ(s.size(), 5u);  // 0, 0.25, 0.5, 0.75 and the end 1.0
    EXPECT_NEAR(s[3].x(), 0.75, 1e-12);
    EXPECT_NEAR(s[4].x(), 1.0, 1e-12);
    const std::vector<Eigen::Vector2d> c = sample_polyline({{0, 0}, {0.3, 0}, {0.3, 0}, {0.3, 0.4}}, 0.25);
    ASSERT_EQ(c.size(), 4u);  // 0, 0.25, 0.5 (0.2 up the second leg), end 0.7
    EXPECT_NEAR((c[2] - Eigen::Vector2d(0.3, 0.2)).norm(), 0.0, 1e-12);
    EXPECT_TRUE(sample_polyline({{1, 1}, {1, 1}}, 0.25).empty());
    EXPECT_THROW(sample_polyline({{0, 0}, {1, 0}}, 0.0), Error);
}

// docs/METRICS.md, "Worked example: Chamfer".
TEST(Chamfer, WorkedExample) {
    const std::vector<EvalPolyline> gt = {line({0, 0}, {4, 0})};
    const std::vector<EvalPolyline> pred = {line({0, 0.4}, {2, 0.4}), line({0, 1.2}, {1, 1.2})};
    const std::vector<double> thresholds = {0.5, 1.0, 1.5};
    const std::vector<ChamferAt> r = chamfer_scores(pred, gt, thresholds, 0.25);
    ASSERT_EQ(r.size(), 3u);
    const ChamferCounts& a = r[0].per_class[0];
    EXPECT_EQ(a.predicted_points, 14);
    EXPECT_EQ(a.ground_truth_points, 17);
    EXPECT_EQ(a.predicted_tp, 9);
    EXPECT_EQ(a.ground_truth_tp, 10);
    EXPECT_NEAR(a.f1(), 0.6143344709897611, 1e-12);
    EXPECT_EQ(r[1].per_class[0].predicted_tp, 9);
    EXPECT_EQ(r[1].per_class[0].ground_truth_tp, 12);
    EXPECT_EQ(r[2].per_class[0].predicted_tp, 14);
    EXPECT_EQ(r[2].per_class[0].ground_truth_tp, 14);
    EXPECT_NEAR(r[2].total.precision(), 1.0, 1e-12);
    EXPECT_NEAR(r[2].total.recall(), 14.0 / 17.0, 1e-12);
    EXPECT_NEAR(r[2].total.f1(), 0.9032258064516129, 1e-12);
    // Classes that neither map has: no points, precision and recall undefined.
    EXPECT_EQ(r[0].per_class[2].predicted_points, 0);
    EXPECT_TRUE(std::isnan(r[0].per_class[2].precision()));
    EXPECT_TRUE(std::isnan(r[0].per_class[2].f1()));
}

TEST(Chamfer, ClassesMustAgree) {
    const std::vector<EvalPolyline> gt = {line({0, 0}, {10, 0}, LaneClass::kYellow),
                                          line({0, 3.5}, {10, 3.5}, LaneClass::kWhiteSolid)};
    const std::vector<EvalPolyline> pred = {line({0, 0.1}, {10, 0.1}, LaneClass::kWhiteSolid),
                                            line({0, 3.5}, {10, 3.5}, LaneClass::kWhiteSolid)};
    const std::vector<double> t = {0.5};
    const ChamferAt r = chamfer_scores(pred, gt, t, 0.5)[0];
    // White solid: the y = 0.1 line is 3.4 m from the white solid truth: half the predicted samples are wrong.
    EXPECT_EQ(r.per_class[1].predicted_points, 42);
    EXPECT_EQ(r.per_class[1].predicted_tp, 21);
    EXPECT_DOUBLE_EQ(r.per_class[1].recall(), 1.0);
    // Yellow: nothing predicted: recall 0, precision undefined, F1 0.
    EXPECT_EQ(r.per_class[2].ground_truth_tp, 0);
    EXPECT_DOUBLE_EQ(r.per_class[2].recall(), 0.0);
    EXPECT_TRUE(std::isnan(r.per_class[2].precision()));
    EXPECT_DOUBLE_EQ(r.per_class[2].f1(), 0.0);
    EXPECT_EQ(r.total.ground_truth_points, 42);
    EXPECT_EQ(r.total.ground_truth_tp, 21);
}

TEST(Chamfer, MatchesBruteForceOnRandomPolylines) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-20.0, 20.0), step(-3.0, 3.0);
    const auto random_map = [&](int n) {
        std::vector<EvalPolyline> m;
        for (int i = 0; i < n; ++i) {
            EvalPolyline p{{}, static_cast<LaneClass>(i % 3)};
            Eigen::Vector2d q(u(rng), u(rng));
            for (int k = 0; k < 6; ++k) {
                p.points_local.push_back(q);
                q += Eigen::Vector2d(step(rng), step(rng)) * (k == 2 ? 6.0 : 1.0);  // one long segment each
            }
            m.push_back(p);
        }
        return m;
    };
    const std::vector<EvalPolyline> pred = random_map(30), gt = random_map(25);
    const std::vector<double> t = {0.5, 1.0, 1.5};
    const std::vector<ChamferAt> r = chamfer_scores(pred, gt, t, 0.3);
    // Exact distance to a segment by projection; the reference checks every segment of the map (no grid).
    const auto seg_dist = [](const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
        const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
        return (a + t * (b - a) - p).norm();
    };
    for (int c = 0; c < 3; ++c) {
        int64_t tp_pred[3] = {0, 0, 0}, n_pred = 0;
        for (const EvalPolyline& p : pred) {
            if (static_cast<int>(p.lane_class) != c) continue;
            for (const Eigen::Vector2d& s : sample_polyline(p.points_local, 0.3)) {
                double d = 1e300;
                for (const EvalPolyline& g : gt)
                    if (g.lane_class == p.lane_class)
                        for (size_t i = 1; i < g.points_local.size(); ++i)
                            d = std::min(d, seg_dist(s, g.points_local[i - 1], g.points_local[i]));
                ++n_pred;
                for (int k = 0; k < 3; ++k) tp_pred[k] += d < t[static_cast<size_t>(k)] ? 1 : 0;
            }
        }
        for (int k = 0; k < 3; ++k) {
            const ChamferCounts& got = r[static_cast<size_t>(k)].per_class[static_cast<size_t>(c)];
            EXPECT_EQ(got.predicted_points, n_pred);
            EXPECT_EQ(got.predicted_tp, tp_pred[k]) << "class " << c << " t " << t[static_cast<size_t>(k)];
            EXPECT_GT(got.predicted_tp, 0);
        }
    }
}

TEST(Chamfer, BadInput) {
    const std::vector<EvalPolyline> ok = {line({0, 0}, {1, 0})};
    const std::vector<EvalPolyline> nan = {line({0, 0}, {std::nan(""), 0})};
    const std::vector<double> t = {0.5}, bad = {0.0};
    EXPECT_THROW(chamfer_scores(ok, nan, t, 0.25), Error);
    EXPECT_THROW(chamfer_scores(ok, ok, bad, 0.25), Error);
}
