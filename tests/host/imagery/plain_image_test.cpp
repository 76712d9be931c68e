// Plain images: the aerial-lanes corner convention on a real 4096 x 4096 tile (decoded once for the binary), world
// files in WGS84 and in a projected CRS, explicit corners.
#include "host/imagery/plain_image.h"

#include "test_util.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <fstream>

namespace {

using host::geo::LatLon;
using host::geo::LocalFrame;
using host::imagery::OutputGrid;
using host::imagery::PlainImageSource;
using namespace imagery_test;

const char* const kSat1 = "aerial-lanes/sat_1.jpg";
const char* const kSat1Lanes = "aerial-lanes/sat_1_lanes.json";

// Decoding a 4096 x 4096 JPEG takes ~0.3 s: once for the whole binary.
class AerialLanes : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        if (!have(kSat1) || !have(kSat1Lanes)) return;
        corner_ = host::imagery::aerial_lanes_corner(data(kSat1Lanes));
        src_ = new PlainImageSource(PlainImageSource::from_aerial_lanes(data(kSat1), corner_));
    }
    static void TearDownTestSuite() {
        delete src_;
        src_ = nullptr;
    }
    void SetUp() override {
        if (src_ == nullptr) GTEST_SKIP() << "needs ../shared/data/" << kSat1 << " and " << kSat1Lanes << ": absent";
    }
    static PlainImageSource* src_;
    static LatLon corner_;
};
PlainImageSource* AerialLanes::src_ = nullptr;
LatLon AerialLanes::corner_;

TEST_F(AerialLanes, CornerIsTheSouthWestCornerFromRegionsJson) {
    // regions.json entry 1 (sat_1), as SOURCE.txt says.
    EXPECT_DOUBLE_EQ(corner_.lat_deg, 42.312408);
    EXPECT_DOUBLE_EQ(corner_.lon_deg, -71.099728);
    ASSERT_EQ(src_->image().cols, 4096);
    ASSERT_EQ(src_->image().rows, 4096);
    // The source repo: max_lat = lat + 512 / 111111, max_lon = lon + 512 / 111111 / cos(lat); row 0 north.
    const double max_lat = corner_.lat_deg + 512.0 / 111111.0;
    const double max_lon = corner_.lon_deg + 512.0 / 111111.0 / std::cos(corner_.lat_deg * M_PI / 180.0);
    const auto near = [](const Eigen::Vector2d& got, double c, double r) {
        EXPECT_NEAR(got.x(), c, 1e-6);
        EXPECT_NEAR(got.y(), r, 1e-6);
    };
    near(src_->pixel_of(corner_), 0.0, 4096.0);                  // south-west: bottom-left corner
    near(src_->pixel_of({max_lat, corner_.lon_deg}), 0.0, 0.0);  // north-west: top-left
    near(src_->pixel_of({max_lat, max_lon}), 4096.0, 0.0);       // north-east: top-right
    near(src_->pixel_of({0.5 * (corner_.lat_deg + max_lat), max_lon}), 4096.0, 2048.0);
    const auto b = src_->bounds_wgs84();
    EXPECT_NEAR(b.min_lat_deg, corner_.lat_deg, 1e-12);
    EXPECT_NEAR(b.max_lat_deg, max_lat, 1e-12);
    EXPECT_NEAR(b.max_lon_deg, max_lon, 1e-12);
}

TEST_F(AerialLanes, EightPixelsPerMetre) {
    const LocalFrame frame(corner_);
    // 100 m east and 100 m north of a point in the middle of the tile, in true metres of the local frame.
    const Eigen::Vector2d mid(256.0, 256.0);
    const Eigen::Vector2d p0 = src_->pixel_of(frame.to_wgs84(mid));
    const Eigen::Vector2d pe = src_->pixel_of(frame.to_wgs84(mid + Eigen::Vector2d(100.0, 0.0)));
    const Eigen::Vector2d pn = src_->pixel_of(frame.to_wgs84(mid + Eigen::Vector2d(0.0, 100.0)));
    // 8 px/m under the source's 111111 m/degree; true metres differ from it by < 0.5 % at 42 deg N.
    EXPECT_NEAR((pe - p0).norm(), 800.0, 4.0);
    EXPECT_NEAR((pn - p0).norm(), 800.0, 4.0);
    EXPECT_NEAR(pe.y(), p0.y(), 0.5);  // east is +col
    EXPECT_NEAR(pn.x(), p0.x(), 0.5);  // north is -row
    EXPECT_LT(pn.y(), p0.y());
}

TEST_F(AerialLanes, TilesNearTheCornerAndInTheMiddle) {
    const LocalFrame frame(corner_);
    // A 0.125 m tile (native resolution) whose top-left is 1 m inside the north-west corner.
    const double top_m = frame.to_local({corner_.lat_deg + 512.0 / 111111.0, corner_.lon_deg}).y();
    const OutputGrid nw = OutputGrid::local_rect(frame, {1.0, top_m - 1.0}, 0.125, 256, 256);
    const auto r = src_->read(nw);
    ASSERT_TRUE(r) << r.reason;
    const cv::Mat coords = src_->source_coords(nw);
    const cv::Vec2d first = coords.at<cv::Vec2d>(0, 0);
    // Pixel (0, 0)'s centre: 1 m (~8 px) plus half an output pixel in from the corner.
    EXPECT_NEAR(first[0], 8.5, 0.1);
    EXPECT_NEAR(first[1], 8.5, 0.1);
    const Diff d = compare_with_bilinear(*r.image, src_->image(), coords);
    EXPECT_LT(d.mean_abs, 0.6);
    EXPECT_LE(d.max_abs, 8.0);
    // 1 m outside the west edge is missing, not filled.
    const auto out = src_->read_local(frame, {-1.0, top_m - 1.0}, 0.125, 256, 256);
    EXPECT_FALSE(out);
    EXPECT_NE(out.reason.find("outside"), std::string::npos) << out.reason;
    // The paper's 0.25 m tile in the middle.
    const OutputGrid mid = OutputGrid::local_rect(frame, {224.0, 288.0}, 0.25, 256, 256);
    const auto m = src_->read(mid);
    ASSERT_TRUE(m) << m.reason;
    const Diff dm = compare_with_bilinear(*m.image, src_->image(), src_->source_coords(mid));
    EXPECT_LT(dm.mean_abs, 0.6);
    EXPECT_LE(dm.max_abs, 8.0);
}

cv::Mat pattern(int w, int h) {
    cv::Mat m(h, w, CV_8UC3);
    for (int r = 0; r < h; ++r)
        for (int c = 0; c < w; ++c)
            m.at<cv::Vec3b>(r, c) = {uchar((c * 7) & 255), uchar((r * 5) & 255), uchar(((c ^ r) * 3) & 255)};
    return m;
}

void write_world_file(const std::string& path, double a, double d, double b, double e, double c, double f) {
    std::ofstream out(path);
    out.precision(17);
    out << a << "\n" << d << "\n" << b << "\n" << e << "\n" << c << "\n" << f << "\n";
}

TEST(PlainImage, WorldFileInWgs84AndUtm) {
    TempDir tmp;
    const cv::Mat rgb = pattern(200, 150);
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    ASSERT_TRUE(cv::imwrite(tmp.str("w.png"), bgr));
    // WGS84 (the default): the centre of the top-left pixel at (16.3, 48.2), 1e-5 degrees per pixel.
    write_world_file(tmp.str("w.pgw"), 1e-5, 0.0, 0.0, -1e-5, 16.3, 48.2);
    const PlainImageSource geo = PlainImageSource::from_world_file(tmp.str("w.png"));
    EXPECT_EQ(cv::norm(geo.image(), rgb, cv::NORM_INF), 0.0);  // decoded as R, G, B
    const Eigen::Vector2d c = geo.pixel_of({48.2, 16.3});
    EXPECT_NEAR(c.x(), 0.5, 1e-6);
    EXPECT_NEAR(c.y(), 0.5, 1e-6);
    const Eigen::Vector2d e = geo.pixel_of({48.2 - 149e-5, 16.3 + 199e-5});
    EXPECT_NEAR(e.x(), 199.5, 1e-6);
    EXPECT_NEAR(e.y(), 149.5, 1e-6);
    // The same image in UTM 33N (EPSG:32633) through a .wld, 0.5 m pixels, rotated by a shear-free 10 degrees.
    const double th = 10.0 * M_PI / 180.0, s = 0.5;
    write_world_file(tmp.str("w.wld"), s * std::cos(th), -s * std::sin(th), -s * std::sin(th), -s * std::cos(th),
                     600000.0, 5340000.0);
    PlainImageSource utm = PlainImageSource::from_world_file(tmp.str("w.png"), "EPSG:32633", tmp.str("w.wld"));
    EXPECT_NE(utm.describe().find("EPSG:32633"), std::string::npos) << utm.describe();
    // GeographicLib's UTM and PROJ's agree: the world file's (C, F) is the centre of pixel (0, 0).
    const Eigen::Vector2d p = utm.pixel_of(host::geo::from_utm({33, true, 600000.0, 5340000.0}));
    EXPECT_NEAR(p.x(), 0.5, 1e-4);
    EXPECT_NEAR(p.y(), 0.5, 1e-4);
    // A tile inside the image equals a plain bilinear sample.
    const LocalFrame frame(host::geo::from_utm({33, true, 600040.0, 5339970.0}));
    const OutputGrid grid = OutputGrid::local_rect(frame, {-10.0, 10.0}, 0.25, 80, 80);
    const auto r = utm.read(grid);
    ASSERT_TRUE(r) << r.reason;
    const Diff d = compare_with_bilinear(*r.image, utm.image(), utm.source_coords(grid));
    EXPECT_LT(d.mean_abs, 1.0);
    EXPECT_LE(d.max_abs, 8.0);
}

TEST(PlainImage, CornersEqualTheEquivalentWorldFile) {
    TempDir tmp;
    const cv::Mat rgb = pattern(64, 32);
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    ASSERT_TRUE(cv::imwrite(tmp.str("c.jpg"), bgr));
    write_world_file(tmp.str("c.jgw"), 0.25, 0.0, 0.0, -0.5, 400000.125, 5000000.0 - 0.25);
    const auto wf = PlainImageSource::from_world_file(tmp.str("c.jpg"), "EPSG:32632");
    const auto co = PlainImageSource::from_corners(tmp.str("c.jpg"), {400000.0, 5000000.0 - 16.0},
                                                   {400000.0 + 16.0, 5000000.0}, "EPSG:32632");
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(wf.geotransform()[i], co.geotransform()[i], 1e-9) << i;
}

TEST(PlainImage, InMemoryMosaicAlphaMarksMissing) {
    // A 4-channel PNG whose right half is transparent: reads there are missing (no data), not black.
    TempDir tmp;
    cv::Mat bgra(64, 64, CV_8UC4, cv::Scalar(10, 20, 30, 255));
    bgra(cv::Rect(32, 0, 32, 64)).setTo(cv::Scalar(0, 0, 0, 0));
    ASSERT_TRUE(cv::imwrite(tmp.str("a.png"), bgra));
    auto src = PlainImageSource::from_corners(tmp.str("a.png"), {16.0, 48.0}, {16.0 + 64e-5, 48.0 + 64e-5});
    EXPECT_NE(src.describe().find("alpha"), std::string::npos);
    const LocalFrame frame({48.0 + 32e-5, 16.0 + 32e-5});
    auto left = src.read_local(frame, {-20.0, 10.0}, 0.5, 20, 20);
    ASSERT_TRUE(left) << left.reason;
    EXPECT_EQ(left.image->at<cv::Vec3b>(5, 5), cv::Vec3b(30, 20, 10));  // R, G, B
    auto right = src.read_local(frame, {5.0, 10.0}, 0.5, 20, 20);
    EXPECT_FALSE(right);
    EXPECT_NE(right.reason.find("no data"), std::string::npos) << right.reason;
}

}  // namespace
