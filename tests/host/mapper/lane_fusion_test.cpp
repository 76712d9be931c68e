// Fusion of the copies of one painted line (host/mapper/lane_fusion.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "host/mapper/mapper.h"
#include "host/mapper/polyline.h"

using host::mapper::MappedLane;
using host::mapper::MapperConfig;

namespace {

// A straight line along x from x0 to x1 at height y, vertices every metre.
MappedLane line(double x0, double x1, double y, size_t points, int lane_class = 1) {
    MappedLane l;
    for (double x = x0; x < x1 + 1e-9; x += 1.0) l.points_local.emplace_back(x, y);
    l.lane_class = lane_class;
    l.confidence = 0.8;
    l.n_points = points;
    l.road_id = 7;
    l.road_ids = {7};
    return l;
}

// The largest distance from any vertex of `a` to the line y = y0 between x0 and x1 (and the x range covered).
double max_offset(const MappedLane& a, double y0) {
    double worst = 0.0;
    for (const auto& p : a.points_local) worst = std::max(worst, std::abs(p.y() - y0));
    return worst;
}

// A lane of another road through the given vertices (class 1, 100 points).
MappedLane side_lane(std::vector<Eigen::Vector2d> points) {
    MappedLane l;
    l.points_local = std::move(points);
    l.lane_class = 1;
    l.n_points = 100;
    l.road_ids = {8};
    return l;
}

double total_length(const std::vector<MappedLane>& lanes) {
    double m = 0.0;
    for (const auto& l : lanes) m += host::mapper::polyline_length(l.points_local);
    return m;
}

}  // namespace

TEST(LaneFusion, CopiesOfOneLineBecomeOneAtTheirSupportWeightedMean) {
    // Three views of one line, 0.3 m apart; the middle one twice as well supported as each other.
    const std::vector<MappedLane> lanes = {line(0, 50, -0.3, 100), line(0, 50, 0.0, 200), line(0, 50, 0.3, 100)};
    const auto fused = host::mapper::finish_lanes(lanes, MapperConfig{});
    ASSERT_EQ(fused.size(), 1u);
    EXPECT_LT(max_offset(fused[0], 0.0), 0.02);  // (-0.3 * 100 + 0 * 200 + 0.3 * 100) / 400 = 0
    EXPECT_NEAR(host::mapper::polyline_length(fused[0].points_local), 50.0, 0.6);
    EXPECT_EQ(fused[0].n_points, 400u);

    // Unequal support: the line moves to the weighted mean offset, (0 * 300 + 0.4 * 100) / 400 = 0.1 m.
    const auto skewed = host::mapper::finish_lanes({line(0, 50, 0.0, 300), line(0, 50, 0.4, 100)}, MapperConfig{});
    ASSERT_EQ(skewed.size(), 1u);
    for (size_t i = 2; i + 2 < skewed[0].points_local.size(); ++i)
        EXPECT_NEAR(skewed[0].points_local[i].y(), 0.1, 0.02) << "vertex " << i;
}

TEST(LaneFusion, DistinctLinesStaySeparate) {
    // Two lines 3.5 m apart with two views each, and a pair of real lines 1.4 m apart (a narrow bike lane's two
    // lines; fuse_m is 1.2 m): four lines.
    const std::vector<MappedLane> lanes = {line(0, 40, 0.0, 200), line(0, 40, 0.4, 100),  line(0, 40, 3.5, 200),
                                           line(0, 40, 3.1, 100), line(0, 40, 10.0, 100), line(0, 40, 11.4, 100)};
    const auto fused = host::mapper::finish_lanes(lanes, MapperConfig{});
    ASSERT_EQ(fused.size(), 4u);
    std::vector<double> ys;
    for (const auto& l : fused) ys.push_back(l.points_local[l.points_local.size() / 2].y());
    std::sort(ys.begin(), ys.end());
    EXPECT_NEAR(ys[0], 0.4 / 3, 0.03);
    EXPECT_NEAR(ys[1], 3.5 - 0.4 / 3, 0.03);
    EXPECT_NEAR(ys[2], 10.0, 0.03);
    EXPECT_NEAR(ys[3], 11.4, 0.03);
}

TEST(LaneFusion, AViewThatOutlastsTheLineExtendsIt) {
    // The skeleton covers x 0..30; a weaker view beside it covers 20..60: one line from 0 to 60.
    const auto fused = host::mapper::finish_lanes({line(0, 30, 0.0, 300), line(20, 60, 0.3, 100)}, MapperConfig{});
    ASSERT_EQ(fused.size(), 1u);
    const auto& pts = fused[0].points_local;
    EXPECT_NEAR(std::min(pts.front().x(), pts.back().x()), 0.0, 0.3);
    EXPECT_NEAR(std::max(pts.front().x(), pts.back().x()), 60.0, 0.6);
}

TEST(LaneFusion, ClassAndConfidenceAreVotedBySupportAndLength) {
    // A solid view (class 1) with more support beside a broken one (class 0): one line, solid.
    auto broken = line(0, 50, 0.3, 100, 0);
    broken.confidence = 0.4;
    const auto fused = host::mapper::finish_lanes({line(0, 50, 0.0, 300, 1), broken}, MapperConfig{});
    ASSERT_EQ(fused.size(), 1u);
    EXPECT_EQ(fused[0].lane_class, 1);
    EXPECT_NEAR(fused[0].confidence, (0.8 * 300 + 0.4 * 100) / 400.0, 0.02);
}

TEST(LaneFusion, OffKeepsEveryCopyAndShortSpursAreDropped) {
    MapperConfig off;
    off.fuse_m = 0.0;
    const std::vector<MappedLane> lanes = {line(0, 50, 0.0, 200), line(0, 50, 0.4, 100), line(100, 102, 0.0, 50)};
    EXPECT_EQ(host::mapper::finish_lanes(lanes, off).size(), 3u);  // the paper's map: copies and specks
    const auto fused = host::mapper::finish_lanes(lanes, MapperConfig{});
    ASSERT_EQ(fused.size(), 1u);  // the 2 m speck is below min_line_length_m (4 m)
    MapperConfig keep = MapperConfig{};
    keep.min_line_length_m = 0.0;
    EXPECT_EQ(host::mapper::finish_lanes(lanes, keep).size(), 2u);
}

TEST(LaneFusion, CrossingLinesAreNotFused) {
    // Two lines crossing at 90 degrees share a point but are not parallel: both survive whole.
    MappedLane vertical;
    for (double y = -20; y <= 20; y += 1.0) vertical.points_local.emplace_back(20.0, y);
    vertical.n_points = 100;
    vertical.road_ids = {8};
    const auto fused = host::mapper::finish_lanes({line(0, 40, 0.0, 200), vertical}, MapperConfig{});
    ASSERT_EQ(fused.size(), 2u);
    for (const auto& l : fused) EXPECT_NEAR(host::mapper::polyline_length(l.points_local), 40.0, 0.6);
}

TEST(LaneFusion, AShortPieceBesideALineIsAStrayViewALongOneIsALine) {
    // 10 m at 1.4 m beside a 50 m line: fused (fuse_short_radius_m 1.5 m); 50 m at 1.4 m: a line of its own
    // (fuse_m 1.2 m).
    EXPECT_EQ(host::mapper::finish_lanes({line(0, 50, 0.0, 300), line(20, 30, 1.4, 30)}, MapperConfig{}).size(), 1u);
    EXPECT_EQ(host::mapper::finish_lanes({line(0, 50, 0.0, 300), line(0, 50, 1.4, 100)}, MapperConfig{}).size(), 2u);
}

TEST(LaneFusion, ALaneThatRunsBesideALineAndLeavesAgainIsCutThere) {
    // A lane comes in from the side, runs 20 m along a line 0.2 m off it and leaves again (joined lanes through a
    // junction whose true lines share a segment): the shared stretch is drawn once, and the line is not pulled.
    const MappedLane b = side_lane({{10.0, 8.0}, {20.0, 0.2}, {40.0, 0.2}, {50.0, 8.0}});
    const auto total = total_length;
    const double side = std::hypot(10.0, 7.8);
    const auto cut = host::mapper::finish_lanes({line(0, 60, 0.0, 300), b}, MapperConfig{});
    EXPECT_NEAR(total(cut), 60.0 + 2 * side, 2.0);
    for (const auto& l : cut) {
        if (host::mapper::polyline_length(l.points_local) > 55.0) { EXPECT_LT(max_offset(l, 0.0), 0.05); }
    }
    MapperConfig keep;
    keep.fuse_cut_crossings = 0;  // roots kept with the lane, as one-sided ones are: the stretch drawn twice
    keep.fuse_root_m = 10.0;      // (where the two roots cover it)
    EXPECT_NEAR(total(host::mapper::finish_lanes({line(0, 60, 0.0, 300), b}, keep)), 60.0 + 2 * side + 20.0, 2.0);
}

TEST(LaneFusion, ACopyBesideALineThatTurnsAwayIsAViewNotABranch) {
    // A view 0.8 m beside a line for 30 m that then turns away (on real tiles: a copy of a kerb line that follows the
    // kerb round a corner): its 30 m beside the line are a view, fused; only its last fuse_root_m and its turn are
    // its own. A branch leaving at a slant would reach past fuse_root_lateral_m within fuse_root_slant_m.
    const MappedLane b = side_lane({{0.0, 0.8}, {30.0, 0.8}, {40.0, 6.0}});
    const auto total = total_length;
    const double turn = std::hypot(10.0, 5.2);
    const auto fused = host::mapper::finish_lanes({line(0, 50, 0.0, 300), b}, MapperConfig{});
    EXPECT_LT(total(fused), 50.0 + turn + 4.0);
    MapperConfig no_cap;
    no_cap.fuse_root_slant_m = 1000.0;  // every sample farther than fuse_root_lateral_m is the root: drawn twice
    EXPECT_GT(total(host::mapper::finish_lanes({line(0, 50, 0.0, 300), b}, no_cap)), 50.0 + 30.0 + turn - 3.0);
}

TEST(LaneBridge, PiecesFacingEachOtherAcrossAGapBecomeOneLine) {
    MapperConfig cfg;
    // Three pieces of one line with 5 m gaps, the middle one drawn backwards.
    MappedLane mid = line(25, 45, 0.1, 50);
    std::reverse(mid.points_local.begin(), mid.points_local.end());
    const auto one = host::mapper::bridge_gaps({line(0, 20, 0.0, 50), mid, line(50, 70, 0.0, 50)}, cfg);
    ASSERT_EQ(one.size(), 1u);
    EXPECT_EQ(one[0].points_local.size(), 21u + 21u + 21u);
    EXPECT_EQ(one[0].n_points, 150u);
    for (size_t i = 1; i < one[0].points_local.size(); ++i)  // ordered along the line
        EXPECT_GT(one[0].points_local[i].x(), one[0].points_local[i - 1].x() - 1e-9) << i;

    // Too far apart, offset sideways, of another class, or not facing each other: left apart.
    EXPECT_EQ(host::mapper::bridge_gaps({line(0, 20, 0.0, 50), line(30, 50, 0.0, 50)}, cfg).size(), 2u);
    EXPECT_EQ(host::mapper::bridge_gaps({line(0, 20, 0.0, 50), line(25, 45, 1.5, 50)}, cfg).size(), 2u);
    EXPECT_EQ(host::mapper::bridge_gaps({line(0, 20, 0.0, 50, 0), line(25, 45, 0.0, 50, 1)}, cfg).size(), 2u);
    MappedLane across;
    for (double y = 2; y <= 20; y += 1.0) across.points_local.emplace_back(25.0, y);
    EXPECT_EQ(host::mapper::bridge_gaps({line(0, 20, 0.0, 50), across}, cfg).size(), 2u);
    cfg.bridge_m = 0.0;
    EXPECT_EQ(host::mapper::bridge_gaps({line(0, 20, 0.0, 50), line(25, 45, 0.0, 50)}, cfg).size(), 2u);
}

TEST(LaneBridge, ARingOfPiecesStaysOpen) {
    // Four sides of a 40 m square, 4 m short at each corner's end: the bridges would close a loop; the last is
    // skipped, so one open line through all four remains.
    std::vector<MappedLane> sides;
    const Eigen::Vector2d c[4] = {{0, 0}, {40, 0}, {40, 40}, {0, 40}};
    for (int k = 0; k < 4; ++k) {
        MappedLane l;
        const Eigen::Vector2d a = c[k], b = c[(k + 1) % 4], d = (b - a).normalized();
        for (double s = 2.0; s <= 38.0 + 1e-9; s += 1.0) l.points_local.push_back(a + s * d);
        l.n_points = 50;
        sides.push_back(l);
    }
    MapperConfig cfg;
    cfg.bridge_angle_rad = 1.6;  // corners turn by 90 degrees
    cfg.bridge_lateral_m = 3.0;
    const auto out = host::mapper::bridge_gaps(sides, cfg);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].points_local.size(), 4u * 37u);
}
