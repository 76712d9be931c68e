// The aerial renderer: determinism, labels on painted lines, distractors off the labels.
#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "host/hdmap/rasterize.h"
#include "host/world/render.h"
#include "host/world/scene.h"
#include "world_fixtures.h"

namespace {

using host::geo::TileGeometry;
using namespace host::world;

// Road-aligned tiles centred on the middle of lanes (a few of each street).
std::vector<TileGeometry> tiles_on_lanes(const host::hdmap::Map& map, int count) {
    std::vector<TileGeometry> out;
    const auto lines = lane_centrelines(map);
    for (std::size_t i = 0; i < lines.size() && static_cast<int>(out.size()) < count; i += 3) {
        const Polyline& l = lines[i];
        if (map.lanes[i].is_intersection || l.size() < 10) continue;
        TileGeometry t;
        t.centre_local = l[l.size() / 2];
        const Eigen::Vector2d d = l[l.size() / 2 + 1] - l[l.size() / 2 - 1];
        t.heading_rad = std::atan2(d.y(), d.x()) + 0.3 * static_cast<double>(out.size() % 3);
        out.push_back(t);
    }
    return out;
}

TEST(Render, IsDeterministicForASeed) {
    const Town& town = world_test::small_town();
    SceneConfig cfg;
    cfg.seed = 5;
    const Scene a = build_scene(town.map, cfg, town.extra_surface), b = build_scene(town.map, cfg, town.extra_surface);
    cfg.seed = 6;
    const Scene c = build_scene(town.map, cfg, town.extra_surface);
    ASSERT_EQ(a.vehicles.size(), b.vehicles.size());
    const AerialRenderer ra(a, 5), rb(b, 5), rc(c, 6);
    for (const TileGeometry& t : tiles_on_lanes(town.map, 4)) {
        const TileVariation v = random_variation(11);
        const cv::Mat ia = ra.render(t, v), ib = rb.render(t, v), ic = rc.render(t, v);
        ASSERT_EQ(ia.type(), CV_8UC3);
        ASSERT_EQ(ia.rows, 256);
        EXPECT_EQ(cv::norm(ia, ib, cv::NORM_INF), 0.0) << "same seed, same tile: identical bytes";
        EXPECT_GT(cv::norm(ia, ic, cv::NORM_L1) / ia.total(), 1.0) << "another seed paints another scene";
    }
}

// On average the image is brighter on the label pixels of white lines than on the asphalt beside them.
TEST(Render, LabelsLieOnPaintedLines) {
    const Town& town = world_test::small_town();
    SceneConfig cfg;
    cfg.seed = 3;
    cfg.vehicles_per_km_lane = cfg.trees_per_km_road = cfg.buildings_per_km_road = cfg.overpass_prob = 0;
    const Scene scene = build_scene(town.map, cfg, town.extra_surface);
    const AerialRenderer r(scene, 3);
    const host::hdmap::SegmentIndex index(town.map);
    double sum[3] = {0, 0, 0}, asphalt = 0;
    long n[3] = {0, 0, 0}, na = 0;
    for (const TileGeometry& t : tiles_on_lanes(town.map, 24)) {
        cv::Mat rgb;
        RenderLayers layers;
        r.render(
            t, random_variation(static_cast<std::uint64_t>(std::abs(t.centre_local.x()) * 1000), {.shift_max_px = 0.0}),
            rgb, &layers);
        const cv::Mat lanes = host::hdmap::rasterize_lanes(index, t);
        cv::Mat grey, any, near;
        cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
        cv::transform(lanes, any, cv::Matx13f(1, 1, 1));
        cv::dilate(any > 0, near, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(9, 9)));
        for (int y = 0; y < grey.rows; ++y)
            for (int x = 0; x < grey.cols; ++x) {
                const cv::Vec3b l = lanes.at<cv::Vec3b>(y, x);
                for (int k = 0; k < 3; ++k)
                    if (l[k]) sum[k] += grey.at<uchar>(y, x), ++n[k];
                if (!near.at<uchar>(y, x) && layers.road.at<uchar>(y, x) == 255 &&
                    !layers.distractor_paint.at<uchar>(y, x))
                    asphalt += grey.at<uchar>(y, x), ++na;
            }
    }
    ASSERT_GT(na, 1000);
    const double mean_asphalt = asphalt / na;
    for (int k = 0; k < 2; ++k) {  // white broken, white solid
        ASSERT_GT(n[k], 500) << "class " << k;
        EXPECT_GT(sum[k] / n[k], mean_asphalt + 12.0) << "class " << k << " vs asphalt " << mean_asphalt;
    }
    ASSERT_GT(n[2], 500);
    EXPECT_GT(sum[2] / n[2], mean_asphalt + 8.0) << "yellow vs asphalt " << mean_asphalt;  // yellow is darker in grey
}

TEST(Render, DistractorsNeverOnLabels) {
    const Town& town = world_test::small_town();
    SceneConfig cfg;
    cfg.seed = 9;
    cfg.stop_line_prob = cfg.crosswalk_prob = cfg.arrow_prob = 1.0;
    cfg.text_prob = 0.5;
    const Scene scene = build_scene(town.map, cfg, town.extra_surface);
    ASSERT_GT(scene.distractors.size(), 50u);
    const AerialRenderer r(scene, 9);
    const host::hdmap::SegmentIndex index(town.map);
    long distractor_px = 0;
    // Tiles at every lane end, where stop lines, crossings and arrows are.
    const auto lines = lane_centrelines(town.map);
    for (std::size_t i = 0; i < lines.size(); ++i) {
        if (town.map.lanes[i].is_intersection || lines[i].size() < 20) continue;
        TileGeometry t;
        t.centre_local = lines[i][lines[i].size() - 10];
        t.heading_rad = 0.2 * static_cast<double>(i);
        cv::Mat rgb;
        RenderLayers layers;
        r.render(t, {}, rgb, &layers);
        const cv::Mat lanes = host::hdmap::rasterize_lanes(index, t);
        for (int y = 0; y < rgb.rows; ++y)
            for (int x = 0; x < rgb.cols; ++x) {
                if (!layers.distractor_paint.at<uchar>(y, x)) continue;
                ++distractor_px;
                if (lanes.at<cv::Vec3b>(y, x) != cv::Vec3b(0, 0, 0)) {
                    // Report how far the pixel is from the nearest labelled segment: the clearance to tune.
                    const Eigen::Vector2d p = t.pixel_centre_to_local(x, y);
                    double best = 1e9;
                    for (const auto& s : index.segments())
                        best = std::min(best, distance_to_segment(s.a_local, s.b_local, p));
                    FAIL() << "distractor on a label at pixel " << x << "," << y << ", " << best
                           << " m from the segment";
                }
            }
    }
    EXPECT_GT(distractor_px, 2000);
}

TEST(Render, MisregistrationShiftsTheImageNotTheLabel) {
    const Town& town = world_test::small_town();
    SceneConfig cfg;
    cfg.seed = 4;
    const Scene scene = build_scene(town.map, cfg, town.extra_surface);
    const AerialRenderer r(scene, 4);
    TileGeometry t = tiles_on_lanes(town.map, 1).at(0);
    t.heading_rad = 0.0;
    TileVariation shifted;
    shifted.shift_px = {3.0, -2.0};
    const cv::Mat a = r.render(t, {}), b = r.render(t, shifted);
    // b(x, y) shows the ground of a(x + 3, y - 2).
    const cv::Mat da = a(cv::Rect(13, 8, 200, 200)), db = b(cv::Rect(10, 10, 200, 200));
    EXPECT_LT(cv::norm(da, db, cv::NORM_L1) / da.total() / 3, 6.0);
    EXPECT_GT(cv::norm(a(cv::Rect(10, 10, 200, 200)), db, cv::NORM_L1) / da.total() / 3, 3.0);
}

// Two lanes side by side whose facing edges are separate, unpainted lines 0.8 m apart (as Argoverse 2 draws a
// bike lane beside a vehicle lane): the gap is asphalt with the closing, and kerb with it off.
TEST(Render, ClosesNarrowGapsBetweenLanesWithOwnBoundaries) {
    host::hdmap::Map map;
    auto line = [&](double y, host::hdmap::BoundaryType type) {
        host::hdmap::Boundary b;
        b.type = type;
        for (int i = 0; i <= 40; ++i) b.points_local.emplace_back(-100.0 + 5.0 * i, y);
        map.boundaries.push_back(b);
        return static_cast<int>(map.boundaries.size()) - 1;
    };
    using host::hdmap::BoundaryType;
    host::hdmap::Lane a, b;  // a: y in [-3.7, -0.4], b: y in [0.4, 3.7]; left is +y
    a.right = {line(-3.7, BoundaryType::kCurb)};
    a.left = {line(-0.4, BoundaryType::kNone)};
    b.right = {line(0.4, BoundaryType::kNone)};
    b.left = {line(3.7, BoundaryType::kCurb)};
    map.lanes = {a, b};
    TileGeometry t;  // north-up: tile row 128 is y = 0, the middle of the gap
    t.centre_local = {0.0, 0.0};
    SceneConfig cfg;
    cfg.vehicles_per_km_lane = cfg.trees_per_km_road = cfg.buildings_per_km_road = cfg.overpass_prob = 0;
    cfg.patches_per_km_lane = cfg.cracks_per_km_lane = 0;
    cfg.stop_line_prob = cfg.crosswalk_prob = cfg.arrow_prob = cfg.text_prob = 0;
    auto gap_row = [&](double close_m, cv::Mat* grey_out) {
        cfg.surface_gap_close_m = close_m;
        const Scene scene = build_scene(map, cfg);
        const AerialRenderer r(scene, 1);
        cv::Mat rgb;
        RenderLayers layers;
        r.render(t, {}, rgb, &layers);
        cv::cvtColor(rgb, *grey_out, cv::COLOR_RGB2GRAY);
        return layers.road;
    };
    cv::Mat grey_open, grey_closed;
    const cv::Mat open = gap_row(0.0, &grey_open), closed = gap_row(1.0, &grey_closed);
    const cv::Rect gap(28, 127, 200, 2), lane(28, 116, 200, 2);  // the gap's middle rows (127-128); rows of lane b
    EXPECT_EQ(cv::countNonZero(open(gap) > 127), 0) << "without the closing the gap is not road";
    EXPECT_EQ(cv::countNonZero(closed(gap) > 127), gap.area()) << "with it the gap is asphalt";
    EXPECT_EQ(cv::countNonZero(closed(lane) == 255), lane.area());
    // Drawn: kerb and sidewalk (bright) in the open gap, asphalt like the lane beside it when closed.
    EXPECT_GT(cv::mean(grey_open(gap))[0], cv::mean(grey_open(lane))[0] + 20.0);
    EXPECT_LT(std::abs(cv::mean(grey_closed(gap))[0] - cv::mean(grey_closed(lane))[0]), 10.0);
}

TEST(Render, BikeLanesGetNoVehicles) {
    // A town where every painted two-way street has a cycle track: with the default kinds no vehicle stands on
    // a bike lane (cars sit within 0.25 m of their lane's centre line; the nearest car lane's centre is >= 1.75 m
    // from a bike lane's), with the list emptied the bike lanes get traffic like every lane.
    TownConfig tc;
    tc.seed = 3;
    tc.target_road_length_m = 3000;
    tc.cycle_track_share = 1.0;
    const Town town = generate_town(tc);
    std::vector<const Polyline*> bike;
    for (const auto& l : town.map.lanes)
        if (l.kind == "biking") bike.push_back(&l.centerline_local);
    ASSERT_GT(bike.size(), 4u);
    auto on_bike_lanes = [&](const SceneConfig& cfg) {
        const Scene scene = build_scene(town.map, cfg, town.extra_surface);
        int n = 0;
        for (const Vehicle& v : scene.vehicles) {
            n += std::any_of(bike.begin(), bike.end(),
                             [&](const Polyline* c) { return distance_to(*c, v.centre) < 0.6; });
        }
        EXPECT_GT(scene.vehicles.size(), 50u);
        return n;
    };
    SceneConfig cfg;
    cfg.seed = 7;
    EXPECT_EQ(on_bike_lanes(cfg), 0);
    cfg.vehicle_free_lane_kinds.clear();
    EXPECT_GT(on_bike_lanes(cfg), 10);
}

}  // namespace
