// Slippy tile folders: written from a source by write_slippy_tiles, read back through SlippyTileSource.
// Synthetic (exact, no shared data) and from the real Vienna GeoTIFF (within the PNG / JPEG q95 tolerance).
#include "host/imagery/geotiff.h"
#include "host/imagery/plain_image.h"
#include "host/imagery/slippy.h"
#include "host/imagery/tile_writer.h"

#include "test_util.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace {

using host::geo::LatLon;
using host::geo::LocalFrame;
using host::imagery::Bounds;
using host::imagery::OutputGrid;
using host::imagery::SlippyTileSource;
using host::imagery::TileFormat;
using namespace imagery_test;
namespace wm = host::geo::web_mercator;

const char* const kVienna = "imagery/vienna-ortho-30cm/44_2_op_2023_30cm.tif";

// An RGB pattern covering exactly the tiles x0..x0+1, y0..y0+1 at zoom z, georeferenced in EPSG:3857.
struct Synthetic {
    static constexpr int kZoom = 18, kX0 = 140000, kY0 = 91000;
    cv::Mat rgb;
    host::imagery::PlainImageSource source() const {
        const double half = M_PI * wm::kEarthRadius_m, m_per_px = 2.0 * half / (256.0 * (1 << kZoom));
        const host::imagery::GeoTransform gt = {kX0 * 256.0 * m_per_px - half, m_per_px, 0.0,
                                                half - kY0 * 256.0 * m_per_px, 0.0,      -m_per_px};
        return {rgb, gt, "EPSG:3857", "synthetic"};
    }
    Synthetic() : rgb(512, 512, CV_8UC3) {
        for (int r = 0; r < rgb.rows; ++r)
            for (int c = 0; c < rgb.cols; ++c)
                rgb.at<cv::Vec3b>(r, c) = {uchar((c * 3) & 255), uchar((r * 5) & 255),
                                           uchar(((c / 8 + r / 8) % 2) * 200)};
    }
    Bounds bbox() const {
        const LatLon nw = wm::from_pixel({kX0 * 256.0 + 1, kY0 * 256.0 + 1}, kZoom);
        const LatLon se = wm::from_pixel({kX0 * 256.0 + 511, kY0 * 256.0 + 511}, kZoom);
        return {se.lat_deg, nw.lon_deg, nw.lat_deg, se.lon_deg};
    }
};

TEST(Slippy, WriterReproducesAnAlignedSourceExactly) {
    TempDir tmp;
    const Synthetic syn;
    auto src = syn.source();
    const auto report = host::imagery::write_slippy_tiles(src, syn.bbox(), Synthetic::kZoom, tmp.str("tiles"));
    EXPECT_EQ(report.written, 4);
    EXPECT_TRUE(report.missing.empty());
    for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) {
            const std::string path = tmp.str("tiles/18/" + std::to_string(Synthetic::kX0 + dx) + "/" +
                                             std::to_string(Synthetic::kY0 + dy) + ".png");
            cv::Mat bgr = cv::imread(path), rgb;
            ASSERT_FALSE(bgr.empty()) << path;
            cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
            // Output pixel centres fall on source pixel centres: bilinear returns the pixels themselves.
            EXPECT_LE(cv::norm(rgb, syn.rgb(cv::Rect(dx * 256, dy * 256, 256, 256)), cv::NORM_INF), 1.0) << path;
        }
    // Read back as a source: the same tile grid gives the same pixels; the zoom comes from the GSD.
    SlippyTileSource tiles(tmp.str("tiles"));
    EXPECT_EQ(tiles.zooms(), std::vector<int>{Synthetic::kZoom});
    const auto r = tiles.read(OutputGrid::web_mercator_tile(Synthetic::kZoom, Synthetic::kX0 + 1, Synthetic::kY0));
    ASSERT_TRUE(r) << r.reason;
    EXPECT_EQ(r.level, Synthetic::kZoom);
    EXPECT_LE(cv::norm(*r.image, syn.rgb(cv::Rect(256, 0, 256, 256)), cv::NORM_INF), 1.0);
    // A local tile spanning all four tiles equals the same read from the in-memory source.
    const LatLon centre =
        wm::from_pixel({Synthetic::kX0 * 256.0 + 256, Synthetic::kY0 * 256.0 + 256}, Synthetic::kZoom);
    const LocalFrame frame(centre);
    const auto a = tiles.read_local(frame, {-20.0, 20.0}, 0.5, 80, 80);
    const auto b = src.read_local(frame, {-20.0, 20.0}, 0.5, 80, 80);
    ASSERT_TRUE(a) << a.reason;
    ASSERT_TRUE(b) << b.reason;
    // Same positions up to ~1e-6 px by two routes (geo::web_mercator vs OGR's EPSG:3857): a position on a 1/32 px
    // bin edge of cv::remap may round either way, which on the pattern's 200-level checker edges is 200 / 32.
    EXPECT_LE(cv::norm(*a.image, *b.image, cv::NORM_INF), 7.0);
    EXPECT_LT(mean_abs_diff(*a.image, *b.image), 0.1);
}

TEST(Slippy, MissingTilesAndZoomsAreReportedNotFilled) {
    TempDir tmp;
    const Synthetic syn;
    auto src = syn.source();
    host::imagery::write_slippy_tiles(src, syn.bbox(), Synthetic::kZoom, tmp.str("tiles"));
    const std::string gone = "18/" + std::to_string(Synthetic::kX0 + 1) + "/" + std::to_string(Synthetic::kY0 + 1);
    std::filesystem::remove(tmp.str("tiles/" + gone + ".png"));
    SlippyTileSource tiles(tmp.str("tiles"));
    const LatLon centre =
        wm::from_pixel({Synthetic::kX0 * 256.0 + 256, Synthetic::kY0 * 256.0 + 256}, Synthetic::kZoom);
    const LocalFrame frame(centre);
    // 0.5 m/px at ~47 deg N needs zoom 18: the tile read spans all four tiles, one of which is gone.
    const auto r = tiles.read_local(frame, {-20.0, 20.0}, 0.5, 80, 80);
    EXPECT_FALSE(r);
    EXPECT_NE(r.reason.find("missing tile " + gone), std::string::npos) << r.reason;
    // Inside a present tile the read works.
    EXPECT_TRUE(tiles.read_local(frame, {-30.0, 30.0}, 0.5, 20, 20));
    // A partial read keeps the three present tiles and marks the missing one's pixels.
    const auto part = tiles.read_partial(OutputGrid::web_mercator_tile(17, Synthetic::kX0 / 2, Synthetic::kY0 / 2));
    ASSERT_TRUE(part) << part.reason;
    EXPECT_NE(part.reason.find("missing tile " + gone), std::string::npos) << part.reason;
    // The zoom 17 tile holds the four zoom 18 tiles (kX0, kY0 are even): the bottom-right quadrant is gone.
    EXPECT_EQ(cv::countNonZero(part.valid(cv::Rect(128, 128, 128, 128))), 0);
    EXPECT_EQ(cv::countNonZero(part.valid(cv::Rect(0, 0, 256, 128))), 256 * 128);
    EXPECT_EQ(cv::countNonZero(part.valid(cv::Rect(0, 128, 128, 128))), 128 * 128);
    // 0.25 m/px needs zoom 19, which the folder lacks.
    const auto fine = tiles.read_local(frame, {-30.0, 30.0}, 0.25, 40, 40);
    EXPECT_FALSE(fine);
    EXPECT_NE(fine.reason.find("finest zoom is 18"), std::string::npos) << fine.reason;
    host::imagery::SlippyOptions coarse;
    coarse.allow_coarser_zoom = true;
    SlippyTileSource upsampled(tmp.str("tiles"), coarse);
    const auto up = upsampled.read_local(frame, {-30.0, 30.0}, 0.25, 40, 40);
    ASSERT_TRUE(up) << up.reason;
    EXPECT_EQ(up.level, 18);
}

TEST(Slippy, CacheStaysWithinItsByteBound) {
    TempDir tmp;
    const Synthetic syn;
    auto src = syn.source();
    host::imagery::write_slippy_tiles(src, syn.bbox(), Synthetic::kZoom, tmp.str("tiles"));
    const std::size_t tile_bytes = 256 * 256 * 3;
    host::imagery::SlippyOptions small;
    small.cache_bytes = 2 * tile_bytes;
    SlippyTileSource tiles(tmp.str("tiles"), small);
    for (int round = 0; round < 2; ++round)
        for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx) {
                ASSERT_TRUE(tiles.read(OutputGrid::web_mercator_tile(18, Synthetic::kX0 + dx, Synthetic::kY0 + dy)));
                EXPECT_LE(tiles.cache_stats().bytes, small.cache_bytes);
                EXPECT_LE(tiles.cache_stats().tiles, 2u);
            }
    // Four tiles cycled through a two-tile LRU: every read decodes again.
    EXPECT_GE(tiles.cache_stats().misses, 8u);
    SlippyTileSource roomy(tmp.str("tiles"));
    for (int round = 0; round < 3; ++round)
        ASSERT_TRUE(roomy.read(OutputGrid::web_mercator_tile(18, Synthetic::kX0, Synthetic::kY0)));
    EXPECT_EQ(roomy.cache_stats().misses, 1u);
    EXPECT_GE(roomy.cache_stats().hits, 2u);
}

// The done-when of issue 4: a slippy folder made from a GeoTIFF reproduces the GeoTIFF's tile.
void check_vienna_round_trip(TileFormat format, int zoom, double max_mean_abs) {
    if (!have(kVienna)) GTEST_SKIP() << "needs ../shared/data/" << kVienna << ": absent";
    TempDir tmp;
    host::imagery::GeoTiffSource tif(data(kVienna));
    const Bounds all = tif.bounds_wgs84();
    const LatLon centre{0.5 * (all.min_lat_deg + all.max_lat_deg), 0.5 * (all.min_lon_deg + all.max_lon_deg)};
    const LocalFrame frame(centre);
    // Tiles around one 64 m network tile, plus a margin.
    const LatLon nw = frame.to_wgs84({-45.0, 45.0}), se = frame.to_wgs84({45.0, -45.0});
    host::imagery::TileWriteOptions opt;
    opt.format = format;
    const auto report = host::imagery::write_slippy_tiles(tif, {se.lat_deg, nw.lon_deg, nw.lat_deg, se.lon_deg}, zoom,
                                                          tmp.str("t"), opt);
    ASSERT_GT(report.written, 0);
    EXPECT_TRUE(report.missing.empty()) << report.missing.front();
    SlippyTileSource tiles(tmp.str("t"));
    const auto want = tif.read_local(frame, {-32.0, 32.0});
    const auto got = tiles.read_local(frame, {-32.0, 32.0});
    ASSERT_TRUE(want) << want.reason;
    ASSERT_TRUE(got) << got.reason;
    EXPECT_EQ(got.level, zoom);
    const double mad = mean_abs_diff(*got.image, *want.image);
    EXPECT_LT(mad, max_mean_abs) << (format == TileFormat::kPng ? "PNG" : "JPEG") << " zoom " << zoom;
    std::printf("Vienna via %s zoom %d (%d tiles): mean |diff| %.3f grey levels\n",
                format == TileFormat::kPng ? "PNG" : "JPEG q95", zoom, report.written, mad);
}

TEST(Slippy, ViennaPngTilesReproduceTheGeoTiffTile) { check_vienna_round_trip(TileFormat::kPng, 20, 3.0); }
TEST(Slippy, ViennaJpegTilesReproduceTheGeoTiffTile) { check_vienna_round_trip(TileFormat::kJpeg, 20, 3.0); }
TEST(Slippy, ViennaZoom19TilesReproduceTheGeoTiffTile) { check_vienna_round_trip(TileFormat::kJpeg, 19, 3.0); }

TEST(Slippy, EdgeTilesOfAGeoTiffAreSkippedAndListed) {
    if (!have(kVienna)) GTEST_SKIP() << "needs ../shared/data/" << kVienna << ": absent";
    TempDir tmp;
    host::imagery::GeoTiffSource tif(data(kVienna));
    const auto report = host::imagery::write_slippy_tiles(tif, tif.bounds_wgs84(), 17, tmp.str("t"));
    // At zoom 17 (205 m tiles) the 500 m raster covers a few tiles entirely; those around its edges are listed.
    EXPECT_GT(report.written, 0);
    ASSERT_FALSE(report.missing.empty());
    std::size_t files = 0;
    for (const auto& e : std::filesystem::recursive_directory_iterator(tmp.str("t"))) files += e.is_regular_file();
    EXPECT_EQ(files, std::size_t(report.written));
    EXPECT_NE(report.missing.front().find("outside"), std::string::npos) << report.missing.front();
}

}  // namespace
