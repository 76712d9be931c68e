// GeoTIFF source on the real Vienna (EPSG:31256), Denver (EPSG:26913) and SpaceNet Vegas (EPSG:4326) files:
// the pixel-to-ground mapping against an independent per-pixel GDAL/OGR computation of the file's own CRS and
// geotransform, the image content against a plain-loop bilinear sample, overviews, uint16 and grey inputs.
#include "host/imagery/geotiff.h"

#include "test_util.h"

#include <cpl_conv.h>
#include <gdal.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

namespace {

using host::geo::LatLon;
using host::geo::LocalFrame;
using host::imagery::GeoTiffSource;
using host::imagery::OutputGrid;
using namespace imagery_test;

const char* const kVienna = "imagery/vienna-ortho-30cm/44_2_op_2023_30cm.tif";
const char* const kDenver = "imagery/denver-15cm/201404_13SED190110_201404_0x1500m_CL_1.tif";
const char* const kVegas = "imagery/spacenet-vegas/RGB-PanSharpen_AOI_2_Vegas_img0.tif";

LatLon centre_of(const host::imagery::Bounds& b) {
    return {0.5 * (b.min_lat_deg + b.max_lat_deg), 0.5 * (b.min_lon_deg + b.max_lon_deg)};
}

// The largest distance (source px) between the coordinates read() samples at and the per-pixel reference.
double max_mapping_error_px(const GeoTiffSource& src, const GdalReference& ref, const OutputGrid& grid) {
    const cv::Mat coords = src.source_coords(grid);
    double worst = 0.0;
    for (int r = 0; r < grid.height_px; ++r)
        for (int c = 0; c < grid.width_px; ++c) {
            const Eigen::Vector2d want = ref.pixel_of(grid.to_wgs84({c + 0.5, r + 0.5}));
            const cv::Vec2d got = coords.at<cv::Vec2d>(r, c);
            worst = std::max(worst, (Eigen::Vector2d(got[0], got[1]) - want).norm());
        }
    return worst;
}

// Mapping within 0.05 px of the reference everywhere, content within bilinear quantization of a plain loop.
void check_against_reference(const std::string& rel, const OutputGrid& grid) {
    GeoTiffSource src(data(rel));
    const GdalReference ref(data(rel));
    const double err_px = max_mapping_error_px(src, ref, grid);
    EXPECT_LT(err_px, 0.05) << rel;
    const auto r = src.read(grid);
    ASSERT_TRUE(r) << r.reason;
    EXPECT_EQ(r.level, 0);
    ASSERT_EQ(r.image->type(), CV_8UC3);
    ASSERT_EQ(r.image->cols, grid.width_px);
    ASSERT_EQ(r.image->rows, grid.height_px);
    const Diff d = compare_with_bilinear(*r.image, ref.read_all(), src.source_coords(grid));
    // cv::remap quantizes bilinear weights to 1/32 px and rounds to 8 bit.
    EXPECT_LT(d.mean_abs, 0.6) << rel;
    EXPECT_LE(d.max_abs, 8.0) << rel;
    std::printf("%s: mapping error %.2g px, content mean |diff| %.3f, max %.1f\n", rel.c_str(), err_px, d.mean_abs,
                d.max_abs);
}

TEST(GeoTiff, ViennaNorthUpTileMatchesFileGeotransform) {
    if (!have(kVienna)) GTEST_SKIP() << "needs ../shared/data/" << kVienna << ": absent";
    const LocalFrame frame(centre_of(GeoTiffSource(data(kVienna)).bounds_wgs84()));
    check_against_reference(kVienna, OutputGrid::local_rect(frame, {-40.0, 70.0}, 0.25, 256, 256));
}

TEST(GeoTiff, ViennaRotatedTileMatchesFileGeotransform) {
    if (!have(kVienna)) GTEST_SKIP() << "needs ../shared/data/" << kVienna << ": absent";
    const LocalFrame frame(centre_of(GeoTiffSource(data(kVienna)).bounds_wgs84()));
    host::geo::TileGeometry tile;
    tile.centre_local = {80.0, -35.0};
    tile.heading_rad = 0.6;
    check_against_reference(kVienna, OutputGrid::local_tile(frame, tile));
}

TEST(GeoTiff, DenverTileMatchesFileGeotransform) {
    if (!have(kDenver)) GTEST_SKIP() << "needs ../shared/data/" << kDenver << ": absent";
    // The file is 57 m x 35 m: a 40 m x 24 m tile from a frame at its centre.
    const LocalFrame frame(centre_of(GeoTiffSource(data(kDenver)).bounds_wgs84()));
    check_against_reference(kDenver, OutputGrid::local_rect(frame, {-20.0, 12.0}, 0.25, 160, 96));
    // At the file's own 0.15 m the tile is close to pixel for pixel.
    check_against_reference(kDenver, OutputGrid::local_rect(frame, {-20.0, 12.0}, 0.15, 256, 160));
}

// Independent of GDAL/PROJ altogether: GeographicLib's UTM 13N and the geotransform's numbers from SOURCE.txt.
// NAD83 and WGS84 are taken as equal here, as PROJ does for this CRS pair (zero-shift "NAD83 to WGS 84 (1)").
TEST(GeoTiff, DenverMatchesGeographicLibUtm) {
    if (!have(kDenver)) GTEST_SKIP() << "needs ../shared/data/" << kDenver << ": absent";
    GeoTiffSource src(data(kDenver));
    const host::imagery::GeoTransform gt = src.geotransform();
    EXPECT_NEAR(gt[0], 519467.50, 0.01);
    EXPECT_NEAR(gt[3], 4311669.77, 0.01);
    const LocalFrame frame(centre_of(src.bounds_wgs84()));
    const OutputGrid grid = OutputGrid::local_rect(frame, {-20.0, 12.0}, 0.25, 160, 96);
    const cv::Mat coords = src.source_coords(grid);
    double worst = 0.0;
    for (int r = 0; r < grid.height_px; r += 7)
        for (int c = 0; c < grid.width_px; c += 7) {
            const host::geo::UtmPoint u = host::geo::to_utm(grid.to_wgs84({c + 0.5, r + 0.5}), 13);
            const Eigen::Vector2d want((u.easting_m - gt[0]) / gt[1], (u.northing_m - gt[3]) / gt[5]);
            const cv::Vec2d got = coords.at<cv::Vec2d>(r, c);
            worst = std::max(worst, (Eigen::Vector2d(got[0], got[1]) - want).norm());
        }
    EXPECT_LT(worst, 0.05);
    std::printf("Denver vs GeographicLib UTM: %.2g px\n", worst);
}

TEST(GeoTiff, VegasEpsg4326WithAlphaReads) {
    if (!have(kVegas)) GTEST_SKIP() << "needs ../shared/data/" << kVegas << ": absent";
    GeoTiffSource src(data(kVegas));
    EXPECT_NE(src.describe().find("EPSG:4326"), std::string::npos) << src.describe();
    const auto b = src.bounds_wgs84();
    EXPECT_NEAR(b.max_lat_deg, 36.2406177, 1e-6);
    EXPECT_NEAR(b.min_lon_deg, -115.1706276, 1e-6);
    const LocalFrame frame(centre_of(b));
    check_against_reference(kVegas, OutputGrid::local_rect(frame, {-32.0, 32.0}, 0.25, 256, 256));
}

TEST(GeoTiff, PartialAndOutsideRequestsAreMissingNotFilled) {
    if (!have(kDenver)) GTEST_SKIP() << "needs ../shared/data/" << kDenver << ": absent";
    GeoTiffSource src(data(kDenver));
    const LocalFrame frame(centre_of(src.bounds_wgs84()));
    const auto partial = src.read_local(frame, {-32.0, 32.0});  // 64 m tile over a 57 m x 35 m file
    EXPECT_FALSE(partial);
    EXPECT_NE(partial.reason.find("outside"), std::string::npos) << partial.reason;
    EXPECT_NE(partial.reason.find(data(kDenver)), std::string::npos) << partial.reason;
    const auto outside = src.read_local(frame, {500.0, 500.0});
    EXPECT_FALSE(outside);
    EXPECT_NE(outside.reason.find("outside"), std::string::npos) << outside.reason;
}

TEST(GeoTiff, PartialReadsMarkWhatIsMissing) {
    if (!have(kDenver)) GTEST_SKIP() << "needs ../shared/data/" << kDenver << ": absent";
    GeoTiffSource src(data(kDenver));
    const GdalReference ref(data(kDenver));
    const LocalFrame frame(centre_of(src.bounds_wgs84()));
    const OutputGrid grid = OutputGrid::local_rect(frame, {-32.0, 32.0}, 0.25, 256, 256);  // 64 m over 57 x 35 m
    const auto r = src.read_partial(grid);
    ASSERT_TRUE(r) << r.reason;
    EXPECT_NE(r.reason.find("outside"), std::string::npos) << r.reason;
    ASSERT_EQ(r.valid.type(), CV_8UC1);
    // The valid part is the file's footprint: 57.4 m x 34.8 m of the 64 m x 64 m tile.
    const double valid_fraction = cv::countNonZero(r.valid) / double(r.valid.total());
    EXPECT_NEAR(valid_fraction, 57.4 * 34.8 / (64.0 * 64.0), 0.01);
    const cv::Mat coords = src.source_coords(grid), img = ref.read_all();
    double worst = 0.0;
    for (int y = 0; y < grid.height_px; ++y)
        for (int x = 0; x < grid.width_px; ++x) {
            const cv::Vec2d s = coords.at<cv::Vec2d>(y, x);
            // Inside the raster's outer edges, with the reader's 1e-3 px tolerance; the ambiguous band is skipped.
            const double margin = std::min({s[0], img.cols - s[0], s[1], img.rows - s[1]});
            if (std::abs(margin) < 2e-3) continue;
            const bool inside = margin > 0.0;
            EXPECT_EQ(r.valid.at<uchar>(y, x) != 0, inside) << x << "," << y;
            if (!inside) {
                EXPECT_EQ(r.image->at<cv::Vec3b>(y, x), cv::Vec3b(0, 0, 0));
                continue;
            }
            const cv::Vec3d want = bilinear(img, {s[0], s[1]});
            for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(r.image->at<cv::Vec3b>(y, x)[k] - want[k]));
        }
    EXPECT_LE(worst, 8.0);
    // Nothing at all there: missing even when partial.
    EXPECT_FALSE(src.read_partial(OutputGrid::local_rect(frame, {500.0, 500.0}, 0.25, 64, 64)));
}

TEST(GeoTiff, ChooseOverviewLevel) {
    using host::imagery::choose_overview_level;
    const std::vector<double> f = {2.0, 4.0, 8.0};
    EXPECT_EQ(choose_overview_level(f, 0.5), 0);
    EXPECT_EQ(choose_overview_level(f, 1.99), 0);
    EXPECT_EQ(choose_overview_level(f, 2.0), 1);
    EXPECT_EQ(choose_overview_level(f, 3.99), 1);
    EXPECT_EQ(choose_overview_level(f, 4.0 - 1e-9), 2);
    EXPECT_EQ(choose_overview_level(f, 100.0), 3);
    EXPECT_EQ(choose_overview_level({8.0, 2.0, 4.0}, 5.0), 3);  // GDAL does not promise an order
    EXPECT_EQ(choose_overview_level({}, 5.0), 0);
}

// A copy of Vienna with overviews 2, 4, 8 (AVERAGE); reads at coarser GSDs use the closest finer overview and
// sample it exactly as they sample full resolution.
TEST(GeoTiff, CoarserRequestsUseTheClosestFinerOverview) {
    if (!have(kVienna)) GTEST_SKIP() << "needs ../shared/data/" << kVienna << ": absent";
    TempDir tmp;
    const std::string copy = tmp.str("vienna-ovr.tif");
    {
        GDALAllRegister();
        GDALDatasetUniquePtr in(GDALDataset::Open(data(kVienna).c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
        GDALDriver* gtiff = GetGDALDriverManager()->GetDriverByName("GTiff");
        GDALDatasetUniquePtr out(gtiff->CreateCopy(copy.c_str(), in.get(), FALSE, nullptr, nullptr, nullptr));
        ASSERT_TRUE(out);
        const int levels[] = {2, 4, 8};
        ASSERT_EQ(out->BuildOverviews("AVERAGE", 3, levels, 0, nullptr, nullptr, nullptr), CE_None);
    }
    GeoTiffSource src(copy);
    ASSERT_EQ(src.overview_factors().size(), 3u);
    const LocalFrame frame(centre_of(src.bounds_wgs84()));
    const GdalReference ref(copy);
    // (GSD, expected level): 0.3 m file, overviews at 0.6, 1.2, 2.4 m.
    const std::pair<double, int> cases[] = {{0.25, 0}, {0.5, 0}, {0.7, 1}, {1.25, 2}, {2.0, 2}, {3.0, 3}};
    for (const auto& [gsd, want_level] : cases) {
        const int side = int(100.0 / gsd);  // a 100 m tile
        const OutputGrid grid = OutputGrid::local_rect(frame, {-50.0, 50.0}, gsd, side, side);
        const auto r = src.read(grid);
        ASSERT_TRUE(r) << r.reason;
        EXPECT_EQ(r.level, want_level) << "gsd " << gsd;
        // The source coordinates are full-resolution ones; the overview's are the same scaled by its size.
        cv::Mat coords = src.source_coords(grid);
        const cv::Mat level_img = ref.read_all(r.level);
        const double sx = double(level_img.cols) / src.width_px(), sy = double(level_img.rows) / src.height_px();
        for (auto it = coords.begin<cv::Vec2d>(); it != coords.end<cv::Vec2d>(); ++it)
            *it = {(*it)[0] * sx, (*it)[1] * sy};
        const Diff d = compare_with_bilinear(*r.image, level_img, coords);
        EXPECT_LT(d.mean_abs, 0.6) << "gsd " << gsd;
        EXPECT_LE(d.max_abs, 8.0) << "gsd " << gsd;
    }
}

// Without overviews a coarse read box-averages the window (d x d, d = floor(source px per output px)) before
// sampling, so it does not alias. On a float raster of sinusoids (periods 64 and 72 px, amplitude 60 each) the box
// and the bilinear step keep the phase: every output pixel is the function at its source coordinate up to the
// filters' attenuation, 60 * (1 - sinc(d / 64)) for the box and 60 * (1 - cos(pi d / 64)) for bilinear between
// samples d apart, per sinusoid. A box off by one source pixel would add up to 60 * 2 pi / 64 = 5.9 levels each.
TEST(GeoTiff, CoarseReadsWithoutOverviewsAreBoxAveragedInPhase) {
    TempDir tmp;
    const std::string path = tmp.str("sines.tif");
    const int n = 1200;
    const auto f = [](double c, double r) {
        return 127.0 + 60.0 * std::sin(2 * M_PI * c / 64.0) + 60.0 * std::sin(2 * M_PI * r / 72.0);
    };
    {
        GDALAllRegister();
        GDALDriver* gtiff = GetGDALDriverManager()->GetDriverByName("GTiff");
        GDALDatasetUniquePtr ds(gtiff->Create(path.c_str(), n, n, 1, GDT_Float32, nullptr));
        double gt[6] = {500000.0, 0.3, 0.0, 5300000.0, 0.0, -0.3};
        ds->SetGeoTransform(gt);
        OGRSpatialReference srs;
        srs.importFromEPSG(32633);
        ds->SetSpatialRef(&srs);
        std::vector<float> v(std::size_t(n) * n);
        for (int r = 0; r < n; ++r)
            for (int c = 0; c < n; ++c) v[std::size_t(r) * n + c] = float(f(c + 0.5, r + 0.5));  // value at the centre
        ASSERT_EQ(ds->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, n, n, v.data(), n, n, GDT_Float32, 0, 0, nullptr),
                  CE_None);
    }
    GeoTiffSource src(path, {std::make_pair(0.0, 255.0)});
    const LocalFrame frame(centre_of(src.bounds_wgs84()));
    for (const auto& [gsd, d] : {std::pair{0.25, 1}, {0.9, 3}, {1.25, 4}, {2.2, 7}}) {
        const int side = int(120.0 / gsd);
        const OutputGrid grid = OutputGrid::local_rect(frame, {-60.0, 60.0}, gsd, side, side);
        const auto r = src.read(grid);
        ASSERT_TRUE(r) << r.reason;
        const cv::Mat coords = src.source_coords(grid);
        double worst = 0.0;
        for (int y = 0; y < side; ++y)
            for (int x = 0; x < side; ++x) {
                const cv::Vec2d s = coords.at<cv::Vec2d>(y, x);
                worst = std::max(worst, std::abs(r.image->at<cv::Vec3b>(y, x)[0] - f(s[0], s[1])));
            }
        const double x = M_PI * d / 64.0;
        const double attenuation = 120.0 * (1.0 - std::sin(x) / x) + 120.0 * (1.0 - std::cos(x));
        EXPECT_LT(worst, 1.5 + attenuation) << "gsd " << gsd << " decimation " << d;
    }
}

// Writes a one-band uint16 GeoTIFF v = 1000 + 200 * band1(Denver), same georeferencing.
std::string write_uint16_grey(const TempDir& tmp, const GdalReference& ref) {
    const std::string path = tmp.str("denver-u16.tif");
    GDALDataset& in = ref.dataset();
    const int w = in.GetRasterXSize(), h = in.GetRasterYSize();
    std::vector<std::uint16_t> v(std::size_t(w) * h);
    EXPECT_EQ(in.GetRasterBand(1)->RasterIO(GF_Read, 0, 0, w, h, v.data(), w, h, GDT_UInt16, 0, 0, nullptr), CE_None);
    for (auto& x : v) x = std::uint16_t(1000 + 200 * x);
    GDALDriver* gtiff = GetGDALDriverManager()->GetDriverByName("GTiff");
    GDALDatasetUniquePtr out(gtiff->Create(path.c_str(), w, h, 1, GDT_UInt16, nullptr));
    double gt[6];
    in.GetGeoTransform(gt);
    out->SetGeoTransform(gt);
    out->SetSpatialRef(in.GetSpatialRef());
    EXPECT_EQ(out->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, w, h, v.data(), w, h, GDT_UInt16, 0, 0, nullptr),
              CE_None);
    return path;
}

TEST(GeoTiff, Uint16GreyIsStretchedTo8BitAndReplicated) {
    if (!have(kDenver)) GTEST_SKIP() << "needs ../shared/data/" << kDenver << ": absent";
    TempDir tmp;
    const GdalReference ref(data(kDenver));
    const std::string path = write_uint16_grey(tmp, ref);
    GeoTiffSource rgb(data(kDenver));
    const LocalFrame frame(centre_of(rgb.bounds_wgs84()));
    const OutputGrid grid = OutputGrid::local_rect(frame, {-20.0, 12.0}, 0.25, 160, 96);
    const auto want = rgb.read(grid);
    ASSERT_TRUE(want) << want.reason;
    // The fixed stretch that inverts the file's scaling reproduces band 1 (red) in all three channels.
    GeoTiffSource grey(path, {std::make_pair(1000.0, 1000.0 + 200.0 * 255.0)});
    const auto got = grey.read(grid);
    ASSERT_TRUE(got) << got.reason;
    cv::Mat red;
    cv::extractChannel(*want.image, red, 0);
    for (int k = 0; k < 3; ++k) {
        cv::Mat ch;
        cv::extractChannel(*got.image, ch, k);
        EXPECT_LE(cv::norm(ch, red, cv::NORM_INF), 1.0) << "channel " << k;
    }
    // The automatic stretch lies inside the data's range and gives a full-contrast image.
    GeoTiffSource auto_grey(path);
    const auto [lo, hi] = auto_grey.stretch_range();
    EXPECT_GE(lo, 1000.0);
    EXPECT_LE(hi, 1000.0 + 200.0 * 255.0);
    EXPECT_GT(hi - lo, 200.0 * 100.0);
    const auto a = auto_grey.read(grid);
    ASSERT_TRUE(a) << a.reason;
    double mn = 0, mx = 0;
    cv::minMaxLoc(a.image->reshape(1), &mn, &mx);
    EXPECT_LT(mn, 30.0);
    EXPECT_GT(mx, 225.0);
}

}  // namespace

// The run's cap on GDAL's block cache, unless the user set GDAL_CACHEMAX (which GDAL reads from the environment).
TEST(GeoTiff, BlockCacheLimitUnlessTheUserSetGdalCachemax) {
    // The test's own process: a GDAL_CACHEMAX in the caller's environment is set aside and put back.
    const char* users = std::getenv("GDAL_CACHEMAX");
    const bool had = users != nullptr;
    const std::string saved = had ? users : "";
    if (had) ::unsetenv("GDAL_CACHEMAX");
    host::imagery::limit_gdal_block_cache(64);
    EXPECT_EQ(GDALGetCacheMax64(), GIntBig{64} * 1024 * 1024);
    GDALSetCacheMax64(GIntBig{512} * 1024 * 1024);
    CPLSetConfigOption("GDAL_CACHEMAX", "512");  // as `GDAL_CACHEMAX=512 sio-mapper run ...` does
    host::imagery::limit_gdal_block_cache(64);
    EXPECT_EQ(GDALGetCacheMax64(), GIntBig{512} * 1024 * 1024);
    CPLSetConfigOption("GDAL_CACHEMAX", nullptr);
    if (had) ::setenv("GDAL_CACHEMAX", saved.c_str(), 1);
}
