// Lane labels: hand-made boundaries on the expected pixels (north-up and rotated tiles), line width, class
// channels, and the spatial index against drawing every segment.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <random>
#include <set>
#include <opencv2/core.hpp>

#include "host/hdmap/io.h"
#include "host/hdmap/rasterize.h"
#include "test_util.h"

namespace hm = host::hdmap;
using host::geo::TileGeometry;

namespace {

hm::Map one_line(hm::BoundaryType type, Eigen::Vector2d a, Eigen::Vector2d b) {
    hm::Map map;
    hm::Boundary bd;
    bd.type = type;
    bd.points_local = {a, b};
    map.boundaries.push_back(bd);
    return map;
}

TileGeometry tile_at(Eigen::Vector2d centre, double heading_rad) {
    TileGeometry t;
    t.centre_local = centre;
    t.heading_rad = heading_rad;
    return t;  // 256 x 256 at 0.25 m/px
}

std::vector<cv::Point> set_pixels(const cv::Mat& img, int channel) {
    std::vector<cv::Point> out;
    for (int r = 0; r < img.rows; ++r)
        for (int c = 0; c < img.cols; ++c)
            if (img.at<cv::Vec3b>(r, c)[channel] != 0) out.emplace_back(c, r);
    return out;
}

// Distance (metres) from the centre of pixel p to segment a-b in the local frame.
double distance_m(const TileGeometry& t, cv::Point p, Eigen::Vector2d a, Eigen::Vector2d b) {
    const Eigen::Vector2d q = t.pixel_centre_to_local(p.x, p.y);
    const double s = std::clamp((q - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    return (q - (a + s * (b - a))).norm();
}

}  // namespace

TEST(Rasterize, NorthUpHorizontalLineLandsOnItsRow) {
    // y = 1.125 m is the centre of row 128 - 1.125 / 0.25 - 0.5 = 123.
    const hm::Map map = one_line(hm::BoundaryType::kWhiteSolid, {-10.0, 1.125}, {10.0, 1.125});
    const cv::Mat img = hm::rasterize_lanes(map, tile_at({0, 0}, 0.0));
    ASSERT_EQ(img.type(), CV_8UC3);
    const auto px = set_pixels(img, 1);
    ASSERT_FALSE(px.empty());
    for (const auto& p : px) EXPECT_EQ(p.y, 123);
    // x = -10 .. 10 m is u = 88 .. 168: columns 88 .. 167 (plus the end pixel OpenCV includes).
    EXPECT_GE(static_cast<int>(px.size()), 80);
    EXPECT_LE(static_cast<int>(px.size()), 81);
    EXPECT_TRUE(set_pixels(img, 0).empty());
    EXPECT_TRUE(set_pixels(img, 2).empty());
    double max_v = 0;
    cv::minMaxLoc(img.reshape(1), nullptr, &max_v);
    EXPECT_EQ(max_v, 1.0);  // 0/1 labels
}

TEST(Rasterize, RotatedTileMatchesTileGeometry) {
    // Heading 90 deg: the tile's +u axis points north, so a north-going line is a row of the image, and the
    // line east of the centre (x = +1.125) is below it (v grows away from "up" = west).
    const hm::Map map = one_line(hm::BoundaryType::kYellowSolid, {1.125, -10.0}, {1.125, 10.0});
    const cv::Mat img = hm::rasterize_lanes(map, tile_at({0, 0}, M_PI / 2));
    const auto px = set_pixels(img, 2);
    ASSERT_GE(px.size(), 80u);
    for (const auto& p : px) EXPECT_EQ(p.y, 132);
}

TEST(Rasterize, OblineLineInARotatedTileStaysWithinHalfAPixel) {
    const TileGeometry t = tile_at({500.0, -200.0}, 0.4);
    const Eigen::Vector2d a(480.0, -215.0), b(515.0, -190.0);
    const cv::Mat img = hm::rasterize_lanes(one_line(hm::BoundaryType::kWhiteBroken, a, b), t);
    const auto px = set_pixels(img, 0);
    ASSERT_GT(px.size(), 100u);
    for (const auto& p : px) EXPECT_LE(distance_m(t, p, a, b), 0.75 * t.gsd_m_per_px) << p;
    // One pixel per step along the major axis (an 8-connected, 1 px line).
    const Eigen::Vector2d pa = t.local_to_pixel(a), pb = t.local_to_pixel(b);
    const bool x_major = std::abs(pb.x() - pa.x()) >= std::abs(pb.y() - pa.y());
    std::map<int, int> per_step;
    for (const auto& p : px) ++per_step[x_major ? p.x : p.y];
    for (const auto& [k, n] : per_step) EXPECT_EQ(n, 1) << k;
}

TEST(Rasterize, LineWidthAndAntiAliasing) {
    const hm::Map map = one_line(hm::BoundaryType::kWhiteSolid, {-10.0, 1.125}, {10.0, 1.125});
    for (int w : {1, 3, 5, 9}) {
        hm::RasterOptions opt;
        opt.line_width_px = w;
        const cv::Mat img = hm::rasterize_lanes(map, tile_at({0, 0}, 0.0), opt);
        int rows = 0;
        for (int r = 0; r < 256; ++r) rows += img.at<cv::Vec3b>(r, 128)[1] != 0;
        EXPECT_EQ(rows, w) << "width " << w;
        EXPECT_NE(img.at<cv::Vec3b>(123 - w / 2, 128)[1], 0);
        EXPECT_NE(img.at<cv::Vec3b>(123 + w / 2, 128)[1], 0);
    }
    hm::RasterOptions aa;
    aa.anti_alias = true;
    const cv::Mat img =
        hm::rasterize_lanes(one_line(hm::BoundaryType::kWhiteSolid, {-10, 1.0}, {10, 1.3}), tile_at({0, 0}, 0.0), aa);
    std::set<int> levels;
    for (int r = 0; r < 256; ++r) levels.insert(img.at<cv::Vec3b>(r, 128)[1]);
    EXPECT_GT(levels.size(), 2u);  // coverage values, not just 0/1
}

TEST(Rasterize, ClassesGoToTheirChannelsAndUnpaintedTypesNowhere) {
    hm::Map map;
    const hm::BoundaryType types[] = {hm::BoundaryType::kWhiteBroken,  hm::BoundaryType::kWhiteSolid,
                                      hm::BoundaryType::kDoubleYellow, hm::BoundaryType::kYellowBroken,
                                      hm::BoundaryType::kCurb,         hm::BoundaryType::kNone,
                                      hm::BoundaryType::kUnknown};
    for (int i = 0; i < 7; ++i) {
        hm::Boundary b;
        b.type = types[i];
        b.points_local = {{-20.0, -12.0 + 4.0 * i + 0.125}, {20.0, -12.0 + 4.0 * i + 0.125}};
        map.boundaries.push_back(b);
    }
    const cv::Mat img = hm::rasterize_lanes(map, tile_at({0, 0}, 0.0));
    auto row_of = [](double y) { return static_cast<int>(128 - y / 0.25); };
    EXPECT_EQ(img.at<cv::Vec3b>(row_of(-11.875), 128), cv::Vec3b(1, 0, 0));
    EXPECT_EQ(img.at<cv::Vec3b>(row_of(-7.875), 128), cv::Vec3b(0, 1, 0));
    EXPECT_EQ(img.at<cv::Vec3b>(row_of(-3.875), 128), cv::Vec3b(0, 0, 1));
    EXPECT_EQ(img.at<cv::Vec3b>(row_of(0.125), 128), cv::Vec3b(0, 0, 1));
    int total = 0;
    for (int c = 0; c < 3; ++c) total += static_cast<int>(set_pixels(img, c).size());
    EXPECT_EQ(total, 4 * 161);  // 40 m = 160 px (+1 end pixel) per painted line; curb/none/unknown: none
}

TEST(Rasterize, FarAwayAndClippedSegmentsAreSafe) {
    const hm::Map map = one_line(hm::BoundaryType::kWhiteSolid, {-1e7, 1.125}, {1e7, 1.125});
    const cv::Mat img = hm::rasterize_lanes(map, tile_at({0, 0}, 0.0));
    EXPECT_EQ(set_pixels(img, 1).size(), 256u);
    const cv::Mat none = hm::rasterize_lanes(map, tile_at({0, 5000}, 0.3));
    EXPECT_TRUE(set_pixels(none, 1).empty());
}

TEST(SegmentIndex, QueriesMatchBruteForceAndTouchOnlyNearbySegmentsOnARealMap) {
    const std::string path = hdmap_test::hdmaps_dir() + "/lanelet2-karlsruhe/mapping_example.osm";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "needs ../shared/data/hdmaps/lanelet2-karlsruhe: absent";
    const hm::Map map = hm::read_lanelet2(path);
    const hm::SegmentIndex index(map);
    const std::size_t n = index.segments().size();
    ASSERT_GT(n, 500u);
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> pos(-1500.0, 1500.0), hdg(-M_PI, M_PI);
    int tiles_with_lanes = 0;
    for (int k = 0; k < 40; ++k) {
        // Half the tiles on a random segment (so they hold lanes), half anywhere.
        const auto& seg = index.segments()[rng() % n];
        const Eigen::Vector2d centre = k % 2 ? Eigen::Vector2d(pos(rng), pos(rng) * 0.35) : seg.a_local;
        const TileGeometry t = tile_at(centre, k % 3 ? hdg(rng) : 0.0);
        Eigen::Vector2d lo, hi;
        hm::tile_bounds_local(t, 3.0, lo, hi);
        const std::vector<int> got = index.query(lo, hi);
        std::vector<int> want;
        for (std::size_t i = 0; i < n; ++i) {
            const auto& s = index.segments()[i];
            const Eigen::Vector2d smin = s.a_local.cwiseMin(s.b_local), smax = s.a_local.cwiseMax(s.b_local);
            if (smax.x() >= lo.x() && smin.x() <= hi.x() && smax.y() >= lo.y() && smin.y() <= hi.y())
                want.push_back(static_cast<int>(i));
        }
        EXPECT_EQ(got, want);
        // A 64 m tile sees a small part of a 3.4 km map (Karlsruhe has long straight segments of 100+ m).
        EXPECT_LT(got.size(), n / 3);
        // The indexed raster equals drawing every segment of the map.
        std::vector<cv::Mat> ch(3);
        for (auto& c : ch) c = cv::Mat::zeros(256, 256, CV_8UC1);
        for (const auto& s : index.segments())
            hm::draw_segment(ch[static_cast<std::size_t>(s.cls)], t, s.a_local, s.b_local, {});
        cv::Mat brute;
        cv::merge(ch, brute);
        const cv::Mat img = hm::rasterize_lanes(index, t);
        EXPECT_EQ(cv::countNonZero(img.reshape(1) != brute.reshape(1)), 0) << "tile " << k;
        tiles_with_lanes += cv::countNonZero(img.reshape(1)) > 0;
    }
    EXPECT_GE(tiles_with_lanes, 20);
}
