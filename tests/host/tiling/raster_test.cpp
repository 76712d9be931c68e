#include "host/tiling/raster.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using Eigen::Vector2d;
using host::geo::TileGeometry;
using host::tiling::LocalRoad;

namespace {

const host::geo::LocalFrame kFrame({47.14, 9.52});

host::tiling::RoadNetwork one_road(std::vector<Vector2d> pts, double width_m) {
    LocalRoad r;
    r.way_id = 7;
    r.points_local = std::move(pts);
    r.width_m = width_m;
    return host::tiling::make_road_network({r}, kFrame);
}

double dist_to_segment(const Vector2d& p, const Vector2d& a, const Vector2d& b) {
    const Vector2d d = b - a;
    const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
    return (p - (a + t * d)).norm();
}

}  // namespace

TEST(RoadMask, HorizontalBandHasTheRequestedWidthInPixels) {
    const auto net = one_road({{-100, 0.3}, {100, 0.3}}, 7.0);
    TileGeometry tile;  // 256 px at 0.25 m, north-up, centred at the origin
    for (const double margin_m : {0.0, 1.5}) {
        const cv::Mat mask = host::tiling::render_road_mask(net, tile, {.margin_m = margin_m});
        ASSERT_EQ(mask.type(), CV_8UC1);
        ASSERT_EQ(mask.rows, 256);
        const int expected_px = static_cast<int>(std::lround((7.0 + 2 * margin_m) / 0.25));  // 28, 40
        for (int col : {0, 17, 128, 255}) {
            EXPECT_EQ(cv::countNonZero(mask.col(col)), expected_px) << "margin " << margin_m << " col " << col;
        }
    }
}

TEST(RoadMask, RotatedBandCoversExactlyThePixelsWithinHalfTheWidth) {
    // A road at 37 degrees in a tile rotated by 100 degrees, 6 m wide + 1 m margins: an 8 m band.
    const double a = 37.0 * std::numbers::pi / 180.0;
    const Vector2d a0(-70 * std::cos(a) + 3, -70 * std::sin(a) - 2), a1(70 * std::cos(a) + 3, 70 * std::sin(a) - 2);
    const auto net = one_road({a0, a1}, 6.0);
    TileGeometry tile;
    tile.centre_local = {1.0, -1.0};
    tile.heading_rad = 100.0 * std::numbers::pi / 180.0;
    const cv::Mat mask = host::tiling::render_road_mask(net, tile, {.margin_m = 1.0});
    const double half_m = 4.0;
    int in_band = 0, wrong = 0;
    for (int row = 0; row < 256; ++row) {
        for (int col = 0; col < 256; ++col) {
            const double d = dist_to_segment(tile.pixel_centre_to_local(col, row), a0, a1);
            const bool on = mask.at<std::uint8_t>(row, col) != 0;
            in_band += on;
            // Within a quarter pixel (6 cm) of the band's edge either answer is fine.
            if ((d < half_m - 0.06 && !on) || (d > half_m + 0.06 && on)) ++wrong;
        }
    }
    EXPECT_EQ(wrong, 0);
    EXPECT_GT(in_band, 256 * 32 - 200);  // ~ 64 m of road x 32 px wide
}

TEST(RoadMask, DrawsNeighbouringRoadsToo) {
    LocalRoad a, b, far;
    a.points_local = {{-50, 0}, {50, 0}};
    b.points_local = {{10, 0}, {10, 60}};
    far.points_local = {{500, 500}, {600, 500}};
    a.width_m = b.width_m = far.width_m = 4.0;
    const auto net = host::tiling::make_road_network({a, b, far}, kFrame);
    TileGeometry tile;
    const cv::Mat mask = host::tiling::render_road_mask(net, tile, {.margin_m = 0.0});
    const auto px = [&](double x, double y) {
        const Vector2d p = tile.local_to_pixel({x, y});
        return mask.at<std::uint8_t>(static_cast<int>(p.y()), static_cast<int>(p.x()));
    };
    EXPECT_EQ(px(-20, 0), 255);
    EXPECT_EQ(px(10, 20), 255);
    EXPECT_EQ(px(-20, 20), 0);
}

// A float mosaic whose pixels hold their own index position: bilinear sampling of a linear field is exact, so
// the crop's values are the mosaic positions it sampled.
TEST(Crop, SamplesTheMosaicAtTheTilesGroundPositionsWithinATenthOfAPixel) {
    host::tiling::Mosaic mosaic;
    mosaic.image.create(400, 500, CV_32FC3);
    for (int r = 0; r < mosaic.image.rows; ++r) {
        for (int c = 0; c < mosaic.image.cols; ++c) mosaic.image.at<cv::Vec3f>(r, c) = {float(c), float(r), 0.f};
    }
    mosaic.top_left_local = {-40.0, 30.0};
    mosaic.gsd_m_per_px = 0.2;  // 100 m x 80 m
    for (const double heading_rad : {0.0, 0.5, 2.0, -2.9}) {
        TileGeometry tile;
        tile.width_px = tile.height_px = 64;
        tile.gsd_m_per_px = 0.3;
        tile.centre_local = {12.3, -9.7};
        tile.heading_rad = heading_rad;
        cv::Mat out;
        EXPECT_TRUE(host::tiling::crop_tile(mosaic, tile, out));
        ASSERT_EQ(out.type(), CV_32FC3);
        double worst_px = 0.0;
        for (int row = 0; row < 64; ++row) {
            for (int col = 0; col < 64; ++col) {
                // Ground truth from the tile geometry alone: mosaic col = (x - x0) / gsd - 0.5 at pixel centres.
                const Vector2d p = tile.pixel_centre_to_local(col, row);
                const double mc = (p.x() - (-40.0)) / 0.2 - 0.5, mr = (30.0 - p.y()) / 0.2 - 0.5;
                const cv::Vec3f v = out.at<cv::Vec3f>(row, col);
                worst_px = std::max({worst_px, std::abs(v[0] - mc), std::abs(v[1] - mr)});
            }
        }
        EXPECT_LT(worst_px, 0.1) << "heading " << heading_rad;
    }
}

TEST(Crop, CheckerboardColoursLandOnTheirGroundSquares) {
    // 1 m squares: red where floor(x) + floor(y) is even, blue otherwise (x east, y north).
    host::tiling::Mosaic mosaic;
    mosaic.top_left_local = {-50.0, 50.0};
    mosaic.gsd_m_per_px = 0.1;
    mosaic.image.create(1000, 1000, CV_8UC3);
    for (int r = 0; r < 1000; ++r) {
        for (int c = 0; c < 1000; ++c) {
            const double x = -50.0 + (c + 0.5) * 0.1, y = 50.0 - (r + 0.5) * 0.1;
            const bool even = (static_cast<int>(std::floor(x)) + static_cast<int>(std::floor(y))) % 2 == 0;
            mosaic.image.at<cv::Vec3b>(r, c) = even ? cv::Vec3b(255, 0, 0) : cv::Vec3b(0, 0, 255);
        }
    }
    for (const double heading_rad : {0.0, 0.7}) {
        TileGeometry tile;  // 64 m at 0.25 m
        tile.centre_local = {3.1, -4.2};
        tile.heading_rad = heading_rad;
        cv::Mat out;
        EXPECT_TRUE(host::tiling::crop_tile(mosaic, tile, out));
        int checked = 0, wrong = 0;
        for (int row = 0; row < 256; ++row) {
            for (int col = 0; col < 256; ++col) {
                const Vector2d p = tile.pixel_centre_to_local(col, row);
                const double fx = p.x() - std::floor(p.x()), fy = p.y() - std::floor(p.y());
                if (std::min({fx, 1 - fx, fy, 1 - fy}) < 0.15) continue;  // near a square edge: blended
                const bool even = (static_cast<int>(std::floor(p.x())) + static_cast<int>(std::floor(p.y()))) % 2 == 0;
                const cv::Vec3b v = out.at<cv::Vec3b>(row, col);
                ++checked;
                wrong += even ? !(v[0] == 255 && v[2] == 0) : !(v[0] == 0 && v[2] == 255);
            }
        }
        EXPECT_GT(checked, 20000);
        EXPECT_EQ(wrong, 0) << "heading " << heading_rad;
    }
    // A tile reaching beyond the mosaic is reported, and its outside pixels are 0.
    TileGeometry edge;
    edge.centre_local = {-45.0, 0.0};
    cv::Mat out;
    EXPECT_FALSE(host::tiling::crop_tile(mosaic, edge, out));
    EXPECT_EQ(out.at<cv::Vec3b>(128, 0), cv::Vec3b(0, 0, 0));
}

TEST(Prepare, MaskedTileKeepsRoadPixelsAndZeroesTheRest) {
    host::tiling::Mosaic mosaic;
    mosaic.image = cv::Mat(800, 800, CV_8UC3, cv::Scalar(10, 200, 30));
    mosaic.top_left_local = {-100.0, 100.0};
    mosaic.gsd_m_per_px = 0.25;
    const auto net = one_road({{-80, -20}, {80, 30}}, 7.0);
    const auto tiles = host::tiling::place_tiles(net, {});
    ASSERT_FALSE(tiles.empty());
    const host::tiling::TilePreparer prep(net, mosaic, {.margin_m = 1.5});
    const auto t = prep.prepare(tiles[tiles.size() / 2], 5);
    EXPECT_EQ(t.index, 5u);
    EXPECT_TRUE(t.imagery_complete);
    ASSERT_EQ(t.image.type(), CV_8UC3);
    ASSERT_TRUE(t.image.isContinuous());
    ASSERT_EQ(t.image.size(), cv::Size(256, 256));
    int road = 0;
    for (int r = 0; r < 256; ++r) {
        for (int c = 0; c < 256; ++c) {
            const bool on = t.mask.at<std::uint8_t>(r, c) != 0;
            road += on;
            ASSERT_EQ(t.image.at<cv::Vec3b>(r, c), on ? cv::Vec3b(10, 200, 30) : cv::Vec3b(0, 0, 0));
        }
    }
    // A road-aligned tile of a straight road: the band is horizontal, 40 px (7 m + 2 x 1.5 m) tall.
    EXPECT_EQ(cv::countNonZero(t.mask.col(128)), 40);
    EXPECT_NEAR(road, 40 * 256, 256);
    EXPECT_EQ(t.fit.degree, 2);
    EXPECT_NEAR(t.coeffs[0], 0.0f, 1e-6f);
    EXPECT_NEAR(t.coeffs[1], 0.0f, 1e-6f);
    EXPECT_NEAR(t.coeffs[2], 0.0f, 1e-6f);
    // A mosaic that is not 8-bit RGB is rejected.
    host::tiling::Mosaic gray{cv::Mat(10, 10, CV_8UC1), {0.0, 0.0}, 0.25};
    EXPECT_THROW(host::tiling::TilePreparer(net, gray), host::tiling::Error);
}
