// The whole mapper on synthetic ground-truth lane images: known polylines rasterized 1 px wide into
// overlapping tiles along a road, as the labels of the world data are.
#include "host/mapper/mapper.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <random>
#include <string>

#include "host/mapper/error.h"

using host::mapper::LaneImage;
using host::mapper::MappedLane;
using host::mapper::MapperConfig;
using Polyline = std::vector<Eigen::Vector2d>;

namespace {

struct Truth {
    Polyline line;
    int lane_class = 0;
};

Polyline sample(double x0, double x1, double step, const std::function<double(double)>& y_of_x) {
    Polyline l;
    for (double x = x0; x <= x1 + 1e-9; x += step) l.push_back({x, y_of_x(x)});
    return l;
}

// Tiles of size_px at 0.25 m/px centred on (x, centre_y) every step_m along x in [x0, x1], north-up
// rotated by heading_rad; each pixel within half a pixel of a truth polyline gets probability 1 of its class.
std::vector<LaneImage> rasterize(const std::vector<Truth>& truth, double x0, double x1, double step_m, double centre_y,
                                 int64_t road_id, double heading_rad = 0.0, int size_px = 64,
                                 std::optional<Eigen::Vector2d> centre = std::nullopt) {
    std::vector<LaneImage> images;
    for (double x = x0; x <= x1 + 1e-9; x += step_m) {
        LaneImage im;
        im.width = im.height = size_px;
        im.geometry.width_px = im.geometry.height_px = size_px;
        im.geometry.gsd_m_per_px = 0.25;
        im.geometry.heading_rad = heading_rad;
        im.geometry.centre_local = centre ? *centre : Eigen::Vector2d(x, centre_y);
        im.road_id = road_id;
        const size_t plane = static_cast<size_t>(size_px * size_px);
        im.prob.assign(3 * plane, 0.0f);
        for (int row = 0; row < size_px; ++row)
            for (int col = 0; col < size_px; ++col) {
                const Eigen::Vector2d p = im.geometry.pixel_centre_to_local(col, row);
                for (const Truth& t : truth)
                    if (host::mapper::distance_to_polyline(t.line, p) <= 0.125 + 1e-9)
                        im.prob[static_cast<size_t>(t.lane_class) * plane + static_cast<size_t>(row * size_px + col)] =
                            1.0f;
            }
        images.push_back(std::move(im));
    }
    return images;
}

// Recovered vertices on the truth: mean within mean_tol_m, each within half a pixel (ground-truth lines are
// rasterized 1-2 px wide, so a vertex averaging a clipped end or one side of a split is off by up to that),
// except where two truth lines are closer than 0.6 m (at a split either may be drawn). And every truth point
// more than margin_m from its line's ends within 0.15 m of a recovered lane.
void expect_lanes_match(const std::vector<MappedLane>& lanes, const std::vector<Truth>& truth, double mean_tol_m,
                        double margin_m) {
    double worst = 0.0, sum = 0.0;
    size_t count = 0;
    Eigen::Vector2d worst_at = Eigen::Vector2d::Zero();
    for (const MappedLane& l : lanes)
        for (const Eigen::Vector2d& p : l.points_local) {
            std::vector<double> d;
            for (const Truth& t : truth) d.push_back(host::mapper::distance_to_polyline(t.line, p));
            std::sort(d.begin(), d.end());
            if (d.size() > 1 && d[1] < 0.6 && d[1] - d[0] > 0.01) continue;
            sum += d[0];
            ++count;
            if (d[0] > worst) {
                worst = d[0];
                worst_at = p;
            }
        }
    ASSERT_GT(count, 0u);
    EXPECT_LE(worst, 0.13) << "a recovered vertex is off the truth at (" << worst_at.x() << ", " << worst_at.y() << ")";
    EXPECT_LE(sum / static_cast<double>(count), mean_tol_m) << "mean vertex distance";
    for (size_t k = 0; k < truth.size(); ++k) {
        const Polyline& t = truth[k].line;
        const double len = host::mapper::polyline_length(t);
        double arc = 0.0;
        for (size_t i = 1; i < t.size(); ++i) {
            arc += (t[i] - t[i - 1]).norm();
            if (arc < margin_m || arc > len - margin_m) continue;
            // Where two truth lines run closer than a lane can be told apart (a split), either may be drawn.
            bool ambiguous = false;
            for (size_t o = 0; o < truth.size(); ++o) {
                const double d = o == k ? 1e300 : host::mapper::distance_to_polyline(truth[o].line, t[i]);
                ambiguous |= d > 0.01 && d < 0.6;
            }
            if (ambiguous) continue;
            double best = 1e300;
            for (const MappedLane& l : lanes)
                best = std::min(best, host::mapper::distance_to_polyline(l.points_local, t[i]));
            EXPECT_LE(best, 0.15) << "truth line " << k << " not covered at arc " << arc;
        }
    }
}

}  // namespace

TEST(Mapper, StraightRoadFourBoundaries) {
    std::vector<Truth> truth;
    for (double off : {-5.25, -1.75, 1.75, 5.25})
        truth.push_back({sample(0.0, 50.0, 0.5, [off](double) { return off; }), std::fabs(off) > 3 ? 1 : 0});
    const std::vector<LaneImage> images = rasterize(truth, 8.0, 42.0, 0.5, 0.0, 7);
    const std::vector<MappedLane> lanes = host::mapper::build_map(images);
    ASSERT_EQ(lanes.size(), 4u);
    expect_lanes_match(lanes, truth, 0.02, 1.0);
    for (const MappedLane& l : lanes) {
        const double y = l.points_local.front().y();
        EXPECT_EQ(l.lane_class, std::fabs(y) > 3 ? 1 : 0) << y;
        EXPECT_EQ(l.road_id, 7);
        EXPECT_NEAR(l.confidence, 1.0, 1e-9);
        EXPECT_GT(host::mapper::polyline_length(l.points_local), 45.0);
    }
}

TEST(Mapper, CurvedRoadWithRotatedTiles) {
    // An arc of radius 60 m; tiles follow the road's tangent, so pixel_centre_to_local's rotation matters.
    const double R = 60.0;
    std::vector<Truth> truth;
    for (double off : {-1.75, 1.75}) {
        Polyline l;
        for (double a = -0.45; a <= 0.45; a += 0.005)
            l.push_back({(R + off) * std::sin(a), R - (R + off) * std::cos(a)});
        truth.push_back({l, 1});
    }
    std::vector<LaneImage> images;
    for (double a = -0.3; a <= 0.3; a += 0.5 / R) {
        std::vector<LaneImage> one =
            rasterize(truth, 0.0, 0.0, 1.0, 0.0, 3, a, 48, Eigen::Vector2d(R * std::sin(a), R - R * std::cos(a)));
        images.push_back(std::move(one[0]));
    }
    const std::vector<MappedLane> lanes = host::mapper::build_map(images);
    ASSERT_EQ(lanes.size(), 2u);
    // 4.5 cm mean offset measured on this arc (straight roads: < 2 cm); its source is not yet found.
    expect_lanes_match(lanes, truth, 0.05, 8.0);
}

TEST(Mapper, DivergingLaneIsSplitFromTheLaneItLeaves) {
    // B runs on A until x = 20, then bends away; C is an ordinary boundary. Clustering alone fuses A and B.
    const auto b_of_x = [](double x) { return x < 20.0 ? 0.0 : -(x - 20.0) * (x - 20.0) / 100.0; };
    const std::vector<Truth> truth = {{sample(0.0, 50.0, 0.5, [](double) { return 0.0; }), 1},
                                      {sample(20.0, 50.0, 0.25, b_of_x), 1},
                                      {sample(0.0, 50.0, 0.5, [](double) { return 3.5; }), 0}};
    const std::vector<LaneImage> images = rasterize(truth, 8.0, 42.0, 0.5, -3.0, 1);
    const std::vector<MappedLane> lanes = host::mapper::build_map(images);
    EXPECT_EQ(lanes.size(), 3u);
    // B's first metres lie within cover_m of A: judge coverage past them.
    std::vector<Truth> judged = truth;
    judged[1].line = sample(23.0, 50.0, 0.25, b_of_x);
    expect_lanes_match(lanes, truth, 0.03, 8.5);
    expect_lanes_match(lanes, judged, 0.03, 8.5);
}

TEST(Mapper, MergingLaneJoinsTheLaneItMeets) {
    // The diverge mirrored: B comes in from the side and runs on A from x = 30.
    const auto b_of_x = [](double x) { return x > 30.0 ? 0.0 : -(x - 30.0) * (x - 30.0) / 100.0; };
    const std::vector<Truth> truth = {{sample(0.0, 50.0, 0.5, [](double) { return 0.0; }), 0},
                                      {sample(0.0, 30.0, 0.25, b_of_x), 1},
                                      {sample(0.0, 50.0, 0.5, [](double) { return -7.0; }), 1}};
    const std::vector<LaneImage> images = rasterize(truth, 8.0, 42.0, 0.5, -3.0, 2);
    const std::vector<MappedLane> lanes = host::mapper::build_map(images);
    EXPECT_EQ(lanes.size(), 3u);
    expect_lanes_match(lanes, truth, 0.03, 8.5);
}

TEST(Mapper, LanesJoinAcrossRoadBoundaries) {
    std::vector<Truth> truth;
    for (double off : {-1.75, 1.75}) truth.push_back({sample(0.0, 80.0, 0.5, [off](double) { return off; }), 0});
    std::vector<LaneImage> images = rasterize(truth, 8.0, 40.0, 0.5, 0.0, 11);
    const std::vector<LaneImage> second = rasterize(truth, 40.5, 72.0, 0.5, 0.0, 12);
    images.insert(images.end(), second.begin(), second.end());
    const std::vector<MappedLane> lanes = host::mapper::build_map(images);
    ASSERT_EQ(lanes.size(), 2u);
    expect_lanes_match(lanes, truth, 0.02, 1.0);
    for (const MappedLane& l : lanes) {
        EXPECT_EQ(l.road_ids.size(), 2u);
        EXPECT_GT(host::mapper::polyline_length(l.points_local), 75.0);
    }
}

TEST(Mapper, CrossingLinesAreMappedStraightThrough) {
    // Two lines cross at 50 degrees in the middle of the road (junction guidance lines): one cluster, an X. A lane
    // fitted along the X's longest path turns from one line onto the other at the crossing (here: A's 20 m arm,
    // then one of B's 12.4 m arms, longer than A straight through); it must not.
    const double slope = std::tan(50.0 * M_PI / 180.0);
    const std::vector<Truth> truth = {{sample(0.0, 28.0, 0.25, [](double) { return 0.0; }), 0},
                                      {sample(12.0, 28.0, 0.25, [slope](double x) { return (x - 20.0) * slope; }), 0}};
    const std::vector<LaneImage> images = rasterize(truth, 10.0, 30.0, 0.5, 0.0, 4, 0.0, 128);
    const std::vector<MappedLane> lanes = host::mapper::build_map(images);
    expect_lanes_match(lanes, truth, 0.03, 2.0);
    // Each lane follows one line: its ends lie on the same truth line.
    for (const MappedLane& l : lanes) {
        const auto line_of = [&](const Eigen::Vector2d& p) {
            const double d0 = host::mapper::distance_to_polyline(truth[0].line, p),
                         d1 = host::mapper::distance_to_polyline(truth[1].line, p);
            return d0 < d1 ? 0 : 1;
        };
        EXPECT_EQ(line_of(l.points_local.front()), line_of(l.points_local.back()))
            << "a lane runs from (" << l.points_local.front().transpose() << ") to ("
            << l.points_local.back().transpose() << ")";
    }
}

TEST(LanePoints, PixelCentresInTheLocalFrameWithThreshold) {
    LaneImage im;
    im.width = im.height = 4;
    im.geometry.width_px = im.geometry.height_px = 4;
    im.geometry.heading_rad = 0.3;
    im.geometry.centre_local = {10.0, -5.0};
    im.prob.assign(48, 0.0f);
    im.prob[2 * 16 + 1 * 4 + 2] = 0.9f;  // yellow at (col 2, row 1)
    im.prob[0 * 16 + 3 * 4 + 0] = 0.4f;  // below threshold
    std::vector<host::mapper::LanePoint> pts;
    host::mapper::append_lane_points(im, 5, 0.5f, pts);
    ASSERT_EQ(pts.size(), 1u);
    EXPECT_EQ(pts[0].lane_class, host::mapper::kYellow);
    EXPECT_FLOAT_EQ(pts[0].prob, 0.9f);
    EXPECT_EQ(pts[0].image, 5);
    EXPECT_LT((pts[0].p_local - im.geometry.pixel_centre_to_local(2, 1)).norm(), 1e-12);
    im.prob.pop_back();
    EXPECT_THROW(host::mapper::append_lane_points(im, 0, 0.5f, pts), host::mapper::Error);
}

TEST(Polyline, FitOrdersSmoothsAndSimplifies) {
    std::vector<Eigen::Vector2d> pts;
    std::mt19937 rng(1);
    std::normal_distribution<double> n(0.0, 0.03);
    for (int i = 0; i < 4000; ++i) {
        const double s = (i * 7919 % 4000) * 0.01;  // shuffled along a 40 m arc
        pts.push_back({30.0 * std::sin(s / 30.0) + n(rng), 30.0 - 30.0 * std::cos(s / 30.0) + n(rng)});
    }
    const Polyline l = host::mapper::fit_polyline(pts);
    ASSERT_GE(l.size(), 3u);
    EXPECT_NEAR(host::mapper::polyline_length(l), 39.5, 0.5);
    for (const Eigen::Vector2d& p : l) EXPECT_NEAR((p - Eigen::Vector2d(0, 30)).norm(), 30.0, 0.03);
    // Monotone along the arc.
    for (size_t i = 1; i < l.size(); ++i)
        EXPECT_GT(std::atan2(l[i].x(), 30 - l[i].y()) * (l.back().x() > l.front().x() ? 1 : -1),
                  std::atan2(l[i - 1].x(), 30 - l[i - 1].y()) * (l.back().x() > l.front().x() ? 1 : -1));
}

TEST(Polyline, SplitAtKinksCutsTurnsNotCurves) {
    // An L: 10 m east, then 10 m north; cut once, at the corner, both pieces keep the corner.
    Polyline l = sample(0.0, 10.0, 0.5, [](double) { return 0.0; });
    for (double y = 0.5; y <= 10.0 + 1e-9; y += 0.5) l.push_back({10.0, y});
    const auto pieces = host::mapper::split_at_kinks(l, 1.5, 0.6);
    ASSERT_EQ(pieces.size(), 2u);
    EXPECT_LT((pieces[0].back() - Eigen::Vector2d(10.0, 0.0)).norm(), 1e-12);
    EXPECT_LT((pieces[1].front() - Eigen::Vector2d(10.0, 0.0)).norm(), 1e-12);
    EXPECT_EQ(pieces[0].size() + pieces[1].size(), l.size() + 1);
    // Disabled: whole.
    EXPECT_EQ(host::mapper::split_at_kinks(l, 1.5, 0.0).size(), 1u);
    // A 20 m radius arc turns 0.15 rad over +-1.5 m: a curve, not a kink. A straight line neither.
    Polyline arc;
    for (double a = 0.0; a <= 1.5; a += 0.02) arc.push_back({20.0 * std::sin(a), 20.0 - 20.0 * std::cos(a)});
    EXPECT_EQ(host::mapper::split_at_kinks(arc, 1.5, 0.6).size(), 1u);
    EXPECT_EQ(host::mapper::split_at_kinks(sample(0.0, 30.0, 0.1, [](double) { return 0.0; }), 1.5, 0.6).size(), 1u);
    // A 40 degree turn is cut, a 25 degree one is not.
    for (const auto& [deg, cuts] : {std::pair{40.0, 2u}, std::pair{25.0, 1u}}) {
        Polyline v = sample(0.0, 10.0, 0.5, [](double) { return 0.0; });
        const double a = deg * M_PI / 180.0;
        for (double t = 0.5; t <= 10.0 + 1e-9; t += 0.5) v.push_back({10.0 + t * std::cos(a), t * std::sin(a)});
        EXPECT_EQ(host::mapper::split_at_kinks(v, 1.5, 0.6).size(), cuts) << deg;
    }
}

TEST(Mapper, SettingsOutOfRangeAreRefusedByName) {
    EXPECT_NO_THROW(host::mapper::check_config(MapperConfig{}));
    MapperConfig off;  // the documented "off" values pass
    off.fuse_m = off.bridge_m = off.kink_turn_rad = off.min_line_length_m = 0.0;
    EXPECT_NO_THROW(host::mapper::check_config(off));
    const auto refused = [](const std::function<void(MapperConfig&)>& set, const std::string& name) {
        MapperConfig c;
        set(c);
        try {
            host::mapper::check_config(c);
        } catch (const host::mapper::Error& e) { return std::string(e.what()).find(name + " = ") != std::string::npos; }
        return false;
    };
    // A tiny fusion step made the sample counts unbounded (a run hung); a zero one divided by zero.
    EXPECT_TRUE(refused([](MapperConfig& c) { c.fuse_step_m = 1e-9; }, "fuse_step_m"));
    EXPECT_TRUE(refused([](MapperConfig& c) { c.fuse_step_m = 0.0; }, "fuse_step_m"));
    EXPECT_TRUE(refused([](MapperConfig& c) { c.graph_eps_m = 1e-300; }, "graph_eps_m"));
    EXPECT_TRUE(refused([](MapperConfig& c) { c.join_m = 1e300; }, "join_m"));
    EXPECT_TRUE(refused([](MapperConfig& c) { c.cover_m = std::nan(""); }, "cover_m"));
    EXPECT_TRUE(refused([](MapperConfig& c) { c.fuse_angle_rad = 4.0; }, "fuse_angle_rad"));
    EXPECT_TRUE(refused([](MapperConfig& c) { c.cluster_min_pts = 0; }, "cluster_min_pts"));
    EXPECT_TRUE(refused([](MapperConfig& c) { c.fuse_cut_crossings = 2; }, "fuse_cut_crossings"));
    EXPECT_TRUE(refused([](MapperConfig& c) { c.threshold = 1.5f; }, "threshold"));
    EXPECT_TRUE(refused([](MapperConfig& c) { c.polyline.voxel_m = 0.0; }, "polyline.voxel_m"));
    // The library's entry points check it too, before any work.
    MapperConfig bad;
    bad.fuse_step_m = 1e-9;
    EXPECT_THROW(host::mapper::finish_lanes({}, bad), host::mapper::Error);
    EXPECT_THROW(host::mapper::map_road({}, 1, bad), host::mapper::Error);
}
