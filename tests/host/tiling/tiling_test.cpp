#include "host/tiling/raster.h"
#include "host/tiling/road_network.h"
#include "host/tiling/tiles.h"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <numbers>

using Eigen::Vector2d;
using host::tiling::LocalRoad;
using host::tiling::Orientation;
using host::tiling::TileSpec;

namespace {

const host::geo::LocalFrame kFrame({47.14, 9.52});

LocalRoad road_of(std::vector<Vector2d> pts, double width_m = 7.0, std::int64_t id = 1) {
    LocalRoad r;
    r.way_id = id;
    r.points_local = std::move(pts);
    r.width_m = width_m;
    return r;
}

// A polyline along y = f(x) with vertices every step_m in x.
std::vector<Vector2d> curve(double x0, double x1, double step_m, const std::function<double(double)>& f) {
    std::vector<Vector2d> pts;
    for (double x = x0; x <= x1 + 1e-9; x += step_m) pts.emplace_back(x, f(x));
    return pts;
}

TileSpec tile_at(const LocalRoad& r, double s_m, double heading_rad, std::size_t road = 0) {
    TileSpec t;
    t.road = road;
    t.s_m = s_m;
    t.geometry.centre_local = r.point_at(s_m);
    t.geometry.heading_rad = heading_rad;
    return t;
}

}  // namespace

TEST(RoadSampling, SamplesAreOneMetreApartAlongTheRoad) {
    LocalRoad r = road_of({{0, 0}, {10.3, 0}, {10.3, 7.9}, {4.0, 12.0}});
    host::tiling::sample_road(r, 1.0);
    const double length = 10.3 + 7.9 + std::hypot(6.3, 4.1);
    EXPECT_NEAR(r.length_m, length, 1e-9);
    ASSERT_EQ(r.samples_local.size(), static_cast<std::size_t>(std::floor(length)) + 2);  // + the end point
    for (std::size_t k = 0; k + 1 < r.samples_s_m.size(); ++k) {
        EXPECT_NEAR(r.samples_s_m[k], static_cast<double>(k), 1e-9);
        // Brute force: walk the polyline to arc length k.
        double s = static_cast<double>(k);
        Vector2d expected = r.points_local.back();
        for (std::size_t i = 1; i < r.points_local.size(); ++i) {
            const double len = (r.points_local[i] - r.points_local[i - 1]).norm();
            if (s <= len) {
                expected = r.points_local[i - 1] + s / len * (r.points_local[i] - r.points_local[i - 1]);
                break;
            }
            s -= len;
        }
        EXPECT_NEAR((r.samples_local[k] - expected).norm(), 0.0, 1e-9) << k;
    }
    EXPECT_NEAR((r.samples_local.back() - Vector2d(4.0, 12.0)).norm(), 0.0, 1e-12);
    // On the first straight segment consecutive samples are exactly 1 m apart.
    for (std::size_t k = 1; k <= 10; ++k) EXPECT_NEAR((r.samples_local[k] - r.samples_local[k - 1]).norm(), 1.0, 1e-9);
    EXPECT_THROW(host::tiling::sample_road(r, 0.0), host::tiling::Error);
}

TEST(TilePlacement, CentresAreStrideApartAndCentredOnTheRoad) {
    auto net = host::tiling::make_road_network(
        {road_of({{0, 0}, {100, 0}}), road_of({{0, 10}, {0, 15}}), road_of({{50, 50}, {50 + 60 * 0.6, 50 + 60 * 0.8}})},
        kFrame);
    host::tiling::TilingConfig cfg;  // stride 8 m, road-aligned
    const auto tiles = host::tiling::place_tiles(net, cfg);
    // 100 m: 13 tiles at 2, 10, ..., 98. 5 m: one at 2.5. 60 m: 8 tiles at 2, 10, ..., 58.
    ASSERT_EQ(tiles.size(), 13u + 1u + 8u);
    for (std::size_t k = 0; k < 13; ++k) {
        EXPECT_EQ(tiles[k].road, 0u);
        EXPECT_NEAR(tiles[k].s_m, 2.0 + 8.0 * k, 1e-9);
        EXPECT_NEAR((tiles[k].geometry.centre_local - Vector2d(2.0 + 8.0 * k, 0)).norm(), 0.0, 1e-9);
        EXPECT_NEAR(tiles[k].geometry.heading_rad, 0.0, 1e-12);
    }
    EXPECT_NEAR(tiles[13].s_m, 2.5, 1e-9);
    EXPECT_NEAR(tiles[13].geometry.heading_rad, std::numbers::pi / 2, 1e-12);
    EXPECT_NEAR(tiles[14].geometry.heading_rad, std::atan2(0.8, 0.6), 1e-12);
    EXPECT_EQ(tiles[14].geometry.width_px, 256);
    EXPECT_DOUBLE_EQ(tiles[14].geometry.gsd_m_per_px, 0.25);

    cfg.orientation = Orientation::kNorthUp;
    for (const auto& t : host::tiling::place_tiles(net, cfg)) EXPECT_EQ(t.geometry.heading_rad, 0.0);
}

TEST(RoadFit, StraightRoadsGiveTheirLineInBothOrientations) {
    // A straight road at 30 degrees through (5, 3).
    const double a = std::numbers::pi / 6;
    auto net = host::tiling::make_road_network(
        {road_of({{5 - 80 * std::cos(a), 3 - 80 * std::sin(a)}, {5 + 80 * std::cos(a), 3 + 80 * std::sin(a)}})},
        kFrame);
    const LocalRoad& r = net.roads[0];
    // Road-aligned at the midpoint: the road is the x axis.
    const auto fa = host::tiling::fit_road_shape(r, tile_at(r, 80.3, a));
    EXPECT_EQ(fa.degree, 2);
    EXPECT_FALSE(fa.steep);
    EXPECT_NEAR(fa.coeffs.norm(), 0.0, 1e-9);
    EXPECT_EQ(fa.num_points, 64);  // x = -31.3 .. 31.7 m at 1 m
    // North-up, centred 2 m east of the road's point at s = 80: y = tan(a) (x + 2 m) in metres.
    TileSpec t = tile_at(r, 80.0, 0.0);
    t.geometry.centre_local += Vector2d(2.0, 0.0);
    const auto fn = host::tiling::fit_road_shape(r, t);
    EXPECT_EQ(fn.degree, 2);
    EXPECT_NEAR(fn.coeffs[0], std::tan(a) * 2.0 / 32.0, 1e-9);
    EXPECT_NEAR(fn.coeffs[1], std::tan(a), 1e-9);
    EXPECT_NEAR(fn.coeffs[2], 0.0, 1e-9);
    EXPECT_LT(fn.rms_residual, 1e-9);
}

TEST(RoadFit, RecoversAParabolaRoadInANorthUpTile) {
    // y = 3 + 0.2 x + 0.01 x^2 (metres), vertices every 0.25 m: in half-size units c = (3/32, 0.2, 0.01 * 32).
    auto net = host::tiling::make_road_network(
        {road_of(curve(-60, 60, 0.25, [](double x) { return 3 + 0.2 * x + 0.01 * x * x; }))}, kFrame);
    const LocalRoad& r = net.roads[0];
    // Tile centred at the local origin: the road sample nearest the curve's point at x = 0.
    double s0 = 0.0;
    for (std::size_t i = 0; i < r.samples_local.size(); ++i) {
        if (std::abs(r.samples_local[i].x()) < std::abs(r.point_at(s0).x())) s0 = r.samples_s_m[i];
    }
    TileSpec t = tile_at(r, s0, 0.0);
    t.geometry.centre_local = Vector2d::Zero();
    const auto f = host::tiling::fit_road_shape(r, t);
    EXPECT_EQ(f.degree, 2);
    // The samples lie on 0.25 m chords of the parabola: their sag (y'' * 0.25^2 / 8 = 0.16 mm) bounds the error.
    EXPECT_NEAR(f.coeffs[0], 3.0 / 32.0, 1e-4);
    EXPECT_NEAR(f.coeffs[1], 0.2, 1e-4);
    EXPECT_NEAR(f.coeffs[2], 0.01 * 32.0, 1e-4);
}

TEST(RoadFit, ArcInARoadAlignedTileMatchesAnIndependentFit) {
    // A left-turning arc of radius 60 m; the tile sits at its middle, aligned with the tangent.
    const double radius = 60.0;
    std::vector<Vector2d> pts;
    for (double t = -1.2; t <= 1.2 + 1e-9; t += 0.01) {
        pts.emplace_back(radius * std::sin(t), radius * (1 - std::cos(t)));
    }
    auto net = host::tiling::make_road_network({road_of(pts)}, kFrame);
    const LocalRoad& r = net.roads[0];
    const double s_mid = 0.5 * r.length_m;
    const double heading = host::tiling::road_heading_rad(r, s_mid, 8.0);
    EXPECT_NEAR(heading, 0.0, 1e-6);
    const auto f = host::tiling::fit_road_shape(r, tile_at(r, s_mid, heading));
    // Reference: Householder QR on the Vandermonde matrix of the exact arc at the samples' x positions (inside
    // the tile: |x| <= 32 m, and y <= 32 m holds for this radius).
    std::vector<double> xs;
    for (const auto& p : r.samples_local) {
        if (std::abs(p.x()) <= 32.0) xs.push_back(p.x());
    }
    Eigen::MatrixXd A(xs.size(), 3);
    Eigen::VectorXd y(xs.size());
    for (Eigen::Index i = 0; i < A.rows(); ++i) {
        const double xn = xs[static_cast<std::size_t>(i)] / 32.0;
        A.row(i) << 1.0, xn, xn * xn;
        const double xm = xs[static_cast<std::size_t>(i)];
        y[i] = (radius - std::sqrt(radius * radius - xm * xm)) / 32.0;
    }
    const Eigen::Vector3d ref = A.householderQr().solve(y);
    EXPECT_EQ(f.num_points, static_cast<int>(xs.size()));
    EXPECT_NEAR((f.coeffs - ref).norm(), 0.0, 2e-4) << f.coeffs.transpose() << " vs " << ref.transpose();
    // And the geometric meaning: c2 ~ h / (2 R) for a gentle curve (the x^4 term adds ~10% at x = h).
    EXPECT_NEAR(f.coeffs[2], 32.0 / (2 * radius), 0.1 * 32.0 / (2 * radius));
    EXPECT_NEAR(f.coeffs[1], 0.0, 1e-6);
}

TEST(RoadFit, UsesOnlyTheTilesOwnRoadAndItsRunThroughTheCentre) {
    // Road 0 runs east; road 1 leaves it northwards at x = 0 (a T-junction); road 0 then makes a hairpin at
    // x = 40 and comes back at y = 20, inside the tile again.
    auto net = host::tiling::make_road_network(
        {road_of({{-40, 0}, {40, 0}, {45, 10}, {-20, 20}}), road_of({{0, 0}, {0, 40}})}, kFrame);
    const LocalRoad& r = net.roads[0];
    const auto f = host::tiling::fit_road_shape(r, tile_at(r, 40.0, 0.0));
    EXPECT_EQ(f.num_points, 65);  // x = -32 .. 32 on y = 0 only
    EXPECT_NEAR(f.coeffs.norm(), 0.0, 1e-12);
}

TEST(RoadFit, DegenerateInputsLowerTheDegree) {
    EXPECT_EQ(host::tiling::fit_quadratic({}).degree, -1);
    const std::vector<Vector2d> one{{0.1, 0.3}};
    const auto f0 = host::tiling::fit_quadratic(one);
    EXPECT_EQ(f0.degree, 0);
    EXPECT_NEAR(f0.coeffs[0], 0.3, 1e-12);
    const std::vector<Vector2d> two{{-0.5, 0.0}, {0.5, 0.2}};
    const auto f1 = host::tiling::fit_quadratic(two);
    EXPECT_EQ(f1.degree, 1);
    EXPECT_NEAR(f1.coeffs[0], 0.1, 1e-12);
    EXPECT_NEAR(f1.coeffs[1], 0.2, 1e-12);
    EXPECT_EQ(f1.coeffs[2], 0.0);
    const std::vector<Vector2d> narrow{{0.0, 0.0}, {0.02, 0.01}, {0.04, 0.03}};  // 1.3 m of road
    EXPECT_EQ(host::tiling::fit_quadratic(narrow).degree, 1);
    // A north-south road in a north-up tile.
    auto net = host::tiling::make_road_network({road_of({{0, -50}, {0.5, 50}})}, kFrame);
    const auto fs = host::tiling::fit_road_shape(net.roads[0], tile_at(net.roads[0], 50.0, 0.0));
    EXPECT_TRUE(fs.steep);
}

TEST(RoadWidth, TagsThenLanesThenClass) {
    host::osm::Road r;
    r.highway = "residential";
    const host::tiling::RoadWidthConfig cfg;
    EXPECT_DOUBLE_EQ(host::tiling::road_width_m(r, cfg), 5.5);
    r.lanes_forward = 2;
    r.lanes_backward = 1;
    EXPECT_DOUBLE_EQ(host::tiling::road_width_m(r, cfg), 3 * 3.5);
    r.lanes = 4;
    EXPECT_DOUBLE_EQ(host::tiling::road_width_m(r, cfg), 4 * 3.5);
    r.width_m = 9.0;
    EXPECT_DOUBLE_EQ(host::tiling::road_width_m(r, cfg), 9.0);
    host::osm::Road odd;
    odd.highway = "raceway";
    EXPECT_DOUBLE_EQ(host::tiling::road_width_m(odd, cfg), cfg.unknown_class_width_m);
}

TEST(RealRoads, LiechtensteinTilesSitOnTheirRoads) {
    const std::string path = std::string(SIO_SHARED_DIR) + "/data/osm/liechtenstein/liechtenstein-2013-08-03.osm.pbf";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "needs ../shared/data/osm/liechtenstein: absent";
    const host::osm::BBox box{47.12, 9.50, 47.16, 9.55};  // Vaduz
    const auto set = host::osm::read_roads(path, {.bbox = box});
    const host::geo::LocalFrame frame({47.14, 9.525});
    const auto net = host::tiling::make_road_network(set.roads, frame);
    const auto tiles = host::tiling::place_tiles(net, {});
    std::size_t expected = 0;
    double length_m = 0.0;
    for (const auto& r : net.roads) {
        expected += static_cast<std::size_t>(std::floor(r.length_m / 8.0)) + 1;
        length_m += r.length_m;
    }
    std::cout << "Vaduz: " << net.roads.size() << " roads, " << length_m << " m, " << tiles.size() << " tiles at 8 m\n";
    EXPECT_EQ(tiles.size(), expected);
    // Local lengths agree with the geodesic ones within the frame's scale error (< 1e-5 here).
    double geodesic_m = 0.0;
    for (const auto& r : set.roads) geodesic_m += host::osm::length_m(r.geometry);
    EXPECT_NEAR(length_m, geodesic_m, 1e-5 * geodesic_m);
    // Every tile's own road passes through its centre pixel, and the fit describes it. Every 7th tile keeps the
    // test fast.
    int bad_fit = 0, steep = 0, checked = 0;
    for (std::size_t i = 0; i < tiles.size(); i += 7) {
        const auto& t = tiles[i];
        const cv::Mat mask = host::tiling::render_road_mask(net, t.geometry, {});
        ASSERT_EQ(mask.at<std::uint8_t>(128, 128), 255) << "tile " << i;
        const auto fit = host::tiling::fit_road_shape(net.roads[t.road], t);
        EXPECT_GE(fit.num_points, 2) << "tile " << i;
        // The centre is on the road, so y(0) = c0 misses it by no more than a few residuals.
        EXPECT_LE(std::abs(fit.coeffs[0]), 3.0 * fit.rms_residual + 0.005) << "tile " << i;
        bad_fit += fit.rms_residual > 0.1;  // 3.2 m: sharp bends or hairpins inside the tile
        steep += fit.steep;                 // the road turns by ~90 degrees or more inside the tile
        ++checked;
    }
    std::cout << "fits with rms > 3.2 m: " << bad_fit << ", steep: " << steep << ", of " << checked << "\n";
    EXPECT_LT(steep, checked / 50);
    EXPECT_LT(bad_fit, checked / 10);
}
