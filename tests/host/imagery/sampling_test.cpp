// The control-grid mapping against per-pixel evaluation, and bilinear sampling against a plain loop.
#include "host/imagery/sampling.h"

#include "test_util.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>

namespace {

using host::imagery::detail::SourceCoords;
using namespace imagery_test;

double max_error_px(const SourceCoords& sc, const host::imagery::detail::PixelFn& fn) {
    double worst = 0.0;
    for (int r = 0; r < sc.height_px(); ++r)
        for (int c = 0; c < sc.width_px(); ++c) worst = std::max(worst, (sc.at(c, r) - fn({c + 0.5, r + 0.5})).norm());
    return worst;
}

// A hostile geotransform's factor (found by tests/fuzz, fuzz_geotiff: 7e51, whose cast to int was undefined
// behaviour) is bounded; ordinary factors are their floor.
TEST(Decimation, IsTheFloorBoundedForAnyFactor) {
    using host::imagery::detail::decimation;
    EXPECT_EQ(decimation(1.9), 1);
    EXPECT_EQ(decimation(2.0), 2);
    EXPECT_EQ(decimation(7.8), 7);
    EXPECT_EQ(decimation(7.33525e51), 1 << 20);
    EXPECT_EQ(decimation(std::numeric_limits<double>::infinity()), 1);
    EXPECT_EQ(decimation(std::numeric_limits<double>::quiet_NaN()), 1);
}

// The buffer behind a read is bounded (found by tests/fuzz, fuzz_geotiff: a 16 x 16 px request whose window made a
// 1.46 GB buffer, and one wider than cv::remap's SHRT_MAX): ordinary windows keep their decimation, oversized ones
// get the smallest larger one whose grown window fits.
TEST(Decimation, BufferIsBoundedOnASideAndInArea) {
    using namespace host::imagery::detail;
    const cv::Size raster(200000, 200000), out(16, 16);
    const auto buffer = [&](const cv::Rect& needed, int d) {
        return decimated_size(decimation_window(needed, d, raster).size(), d);
    };
    EXPECT_EQ(bounded_decimation({100, 100, 362, 362}, 1, raster, {256, 256}), 1);
    EXPECT_EQ(bounded_decimation({100, 100, 4000, 4000}, 3, raster, {1400, 1400}), 3);
    for (const cv::Rect needed : {cv::Rect(0, 0, 64000, 64), cv::Rect(10, 10, 64, 190000), cv::Rect(5, 5, 9000, 9000),
                                  cv::Rect(0, 0, 200000, 200000)}) {
        const int d = bounded_decimation(needed, 1, raster, out);
        const cv::Size b = buffer(needed, d);
        EXPECT_LE(std::max(b.width, b.height), kMaxBufferSide_px) << needed;
        EXPECT_LE(double(b.width) * b.height, kMaxBuffer_px) << needed;
        // The smallest that fits: one less does not (d > 1 here, every window is oversized at 1).
        ASSERT_GT(d, 1) << needed;
        const cv::Size c = buffer(needed, d - 1);
        EXPECT_TRUE(std::max(c.width, c.height) > kMaxBufferSide_px || double(c.width) * c.height > kMaxBuffer_px)
            << needed << " d " << d;
    }
    // A large output may have a buffer of four times its pixels.
    EXPECT_EQ(bounded_decimation({0, 0, 10000, 10000}, 1, raster, {8000, 8000}), 1);
}

TEST(SourceCoords, AffineNeedsOnlyTheCoarsestGrid) {
    const auto fn = [](const Eigen::Vector2d& p) {
        return Eigen::Vector2d(3.0 + 1.2 * p.x() - 0.3 * p.y(), 7.0 + 0.4 * p.x() + 0.9 * p.y());
    };
    for (const auto& [w, h] : {std::pair{256, 256}, {1, 1}, {1, 40}, {33, 1}, {31, 32}, {33, 65}, {127, 13}}) {
        const SourceCoords sc = SourceCoords::build(w, h, fn);
        EXPECT_EQ(sc.step_px(), SourceCoords::kInitialStep_px) << w << "x" << h;
        EXPECT_LT(max_error_px(sc, fn), 1e-9) << w << "x" << h;
    }
    EXPECT_NEAR(SourceCoords::build(64, 64, fn).min_scale(),
                std::sqrt(0.5 * (1.44 + 0.09 + 0.16 + 0.81 -
                                 std::sqrt(std::pow(2.5, 2) - 4 * std::pow(1.2 * 0.9 + 0.3 * 0.4, 2)))),
                1e-9);
}

TEST(SourceCoords, CurvedMappingsRefineUntilWithinTolerance) {
    // Curvature far beyond any real projection: the grid halves until the measured error is below tolerance,
    // and the error over every pixel stays within a small multiple of it.
    for (double k : {1e-4, 1e-3, 1e-2}) {
        const auto fn = [k](const Eigen::Vector2d& p) {
            return Eigen::Vector2d(p.x() + k * p.y() * p.y(), p.y() + k * std::sin(p.x() / 9.0) * 50.0);
        };
        const SourceCoords sc = SourceCoords::build(200, 150, fn, 0.01);
        EXPECT_LE(sc.measured_error_px(), 0.01) << k;
        EXPECT_LT(max_error_px(sc, fn), 0.05) << "k " << k << " step " << sc.step_px();
    }
}

TEST(SourceCoords, WindowAndRemapMapsAgree) {
    const auto fn = [](const Eigen::Vector2d& p) { return Eigen::Vector2d(100.25 + 0.5 * p.x(), 40.75 + 0.5 * p.y()); };
    const SourceCoords sc = SourceCoords::build(64, 32, fn);
    const cv::Rect win = host::imagery::detail::sample_window(sc, {1.0, 1.0}, {1000, 1000});
    // Sample positions 100.5 .. 132 (x), 41 .. 56.5 (y); indices are 0.5 less; an integer last index needs no
    // neighbour.
    EXPECT_EQ(win.x, 100);
    EXPECT_EQ(win.y, 40);
    EXPECT_EQ(win.x + win.width, 133);
    EXPECT_EQ(win.y + win.height, 57);
    cv::Mat mx, my;
    sc.fill_remap({1.0, 1.0}, {double(win.x), double(win.y)}, mx, my);
    EXPECT_FLOAT_EQ(mx.at<float>(0, 0), 100.5f - 100.0f - 0.5f);
    EXPECT_FLOAT_EQ(my.at<float>(31, 63), 40.75f + 0.5f * 31.5f - 40.0f - 0.5f);
    // Clipped at the raster, missing entirely outside it.
    EXPECT_EQ(host::imagery::detail::sample_window(sc, {1.0, 1.0}, {110, 50}), cv::Rect(100, 40, 10, 10));
    EXPECT_TRUE(host::imagery::detail::sample_window(sc, {1.0, 1.0}, {90, 30}).empty());
}

TEST(SampleBilinear, MatchesAPlainLoopAndCountsOutside) {
    std::mt19937 rng(42);
    cv::Mat src(37, 53, CV_8UC3);
    cv::randu(src, 0, 256);
    const auto fn = [](const Eigen::Vector2d& p) {
        return Eigen::Vector2d(2.0 + 0.61 * p.x() + 0.2 * p.y(), 8.0 - 0.1 * p.x() + 0.57 * p.y());
    };
    const SourceCoords sc = SourceCoords::build(61, 47, fn);
    cv::Mat mx, my;
    sc.fill_remap({1.0, 1.0}, {0.0, 0.0}, mx, my);
    const auto s = host::imagery::detail::sample_bilinear(src, {}, mx, my);
    EXPECT_EQ(s.outside_px, 0);
    cv::Mat coords(47, 61, CV_64FC2);
    for (int r = 0; r < 47; ++r)
        for (int c = 0; c < 61; ++c) {
            const Eigen::Vector2d p = sc.at(c, r);
            coords.at<cv::Vec2d>(r, c) = {p.x(), p.y()};
        }
    const Diff d = compare_with_bilinear(s.image, src, coords);
    // Random noise is the worst case for the 1/32 px weight quantization: up to 1/64 px in each axis, i.e.
    // 2 * 255 / 64 levels, plus rounding to 8 bit.
    EXPECT_LE(d.max_abs, 2.0 * 255.0 / 64.0 + 0.5);
    EXPECT_LT(d.mean_abs, 1.0);
    // Shifted 10 px left, columns beyond the left edge count as outside; a mask of zeros counts as no data.
    sc.fill_remap({1.0, 1.0}, {10.0, 0.0}, mx, my);
    const auto shifted =
        host::imagery::detail::sample_bilinear(src, cv::Mat(src.size(), CV_8UC1, cv::Scalar(0)), mx, my);
    EXPECT_GT(shifted.outside_px, 0);
    EXPECT_EQ(shifted.outside_px + shifted.no_data_px, long(61 * 47));
    EXPECT_NE(host::imagery::detail::missing_reason(shifted, "x.tif").find("outside x.tif"), std::string::npos);
}

}  // namespace
