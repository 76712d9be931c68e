// Bad input gives host::imagery::Error with a one-line message naming the file (no shared data needed).
#include "host/imagery/geotiff.h"
#include "host/imagery/plain_image.h"
#include "host/imagery/slippy.h"

#include "test_util.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <vector>

namespace {

using host::imagery::Error;
using namespace imagery_test;

// Runs f, expects an Error whose message is one line and contains every needle.
template <class F>
void expect_error(F&& f, std::initializer_list<std::string> needles) {
    try {
        f();
        ADD_FAILURE() << "no Error thrown";
    } catch (const Error& e) {
        const std::string msg = e.what();
        EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
        for (const std::string& n : needles)
            EXPECT_NE(msg.find(n), std::string::npos) << "'" << n << "' not in: " << msg;
    }
}

void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

cv::Mat pattern(int w, int h) {
    cv::Mat m(h, w, CV_8UC3);
    for (int r = 0; r < h; ++r)
        for (int c = 0; c < w; ++c) m.at<cv::Vec3b>(r, c) = {uchar(c * 7), uchar(r * 5), uchar((c + r) * 3)};
    return m;
}

// A small GeoTIFF with a geotransform and, optionally, a CRS.
std::string write_geotiff(const std::string& path, const char* crs) {
    GDALAllRegister();
    GDALDriver* gtiff = GetGDALDriverManager()->GetDriverByName("GTiff");
    GDALDatasetUniquePtr ds(gtiff->Create(path.c_str(), 16, 16, 3, GDT_Byte, nullptr));
    double gt[6] = {500000.0, 1.0, 0.0, 5000000.0, 0.0, -1.0};
    ds->SetGeoTransform(gt);
    if (crs != nullptr) {
        OGRSpatialReference srs;
        srs.SetFromUserInput(crs);
        ds->SetSpatialRef(&srs);
    }
    return path;
}

// A file named .tif that is another GDAL format is refused at the door: only image drivers may open it. GDAL's
// CTable2 driver (PROJ grid-shift files) allocated what a hostile header claimed while opening (1.7 GB for 441
// bytes: tests/fuzz, fuzz_geotiff); this header claims 1000 x 1000 cells, harmless if it were opened, which it
// was before (then failing further on, or not at all).
TEST(ImageryErrors, AGridShiftFileNamedTifIsNotOpenedByItsDriver) {
    TempDir tmp;
    std::string header(160, '\0');
    header.replace(0, 9, "CTABLE V2");
    const double deg = 3.14159265358979 / 180;
    const double ll_lon = 16 * deg, ll_lat = 48 * deg, step = 0.01 * deg;
    const int32_t cells = 1000;
    std::memcpy(&header[96], &ll_lon, 8);
    std::memcpy(&header[104], &ll_lat, 8);
    std::memcpy(&header[112], &step, 8);
    std::memcpy(&header[120], &step, 8);
    std::memcpy(&header[128], &cells, 4);
    std::memcpy(&header[132], &cells, 4);
    const std::string path = tmp.str("grid.tif");
    std::ofstream(path, std::ios::binary) << header;
    expect_error([&] { host::imagery::GeoTiffSource s(path); }, {path, "not a raster"});
}

TEST(ImageryErrors, GeoTiffBadInputs) {
    TempDir tmp;
    const std::string missing = tmp.str("nope.tif");
    expect_error([&] { host::imagery::GeoTiffSource s(missing); }, {missing, "not found"});
    const std::string text = tmp.str("text.tif");
    write_text(text, "this is not a raster\n");
    expect_error([&] { host::imagery::GeoTiffSource s(text); }, {text, "not a raster"});
    const std::string png = tmp.str("plain.png");
    cv::imwrite(png, pattern(16, 16));
    expect_error([&] { host::imagery::GeoTiffSource s(png); }, {png, "no georeferencing"});
    const std::string no_crs = write_geotiff(tmp.str("no-crs.tif"), nullptr);
    expect_error([&] { host::imagery::GeoTiffSource s(no_crs); }, {no_crs, "no CRS"});
    // An engineering (local) CRS has no relation to WGS84.
    const std::string local = write_geotiff(tmp.str("local.tif"), R"(LOCAL_CS["site grid",UNIT["metre",1]])");
    expect_error([&] { host::imagery::GeoTiffSource s(local); }, {local});
}

TEST(ImageryErrors, PlainImageBadInputs) {
    TempDir tmp;
    const std::string missing = tmp.str("nope.jpg");
    expect_error(
        [&] {
            host::imagery::PlainImageSource::from_aerial_lanes(missing, {42.0, -71.0});
        },
        {missing, "not found"});
    const std::string text = tmp.str("fake.jpg");
    write_text(text, "not a jpeg");
    expect_error(
        [&] {
            host::imagery::PlainImageSource::from_aerial_lanes(text, {42.0, -71.0});
        },
        {text, "not an image"});
    const std::string png = tmp.str("a.png");
    cv::imwrite(png, pattern(16, 16));
    expect_error([&] { host::imagery::PlainImageSource::from_world_file(png); }, {png, "no world file", "a.pgw"});
    write_text(tmp.str("a.pgw"), "1\n0\n0\n-1\n");
    expect_error([&] { host::imagery::PlainImageSource::from_world_file(png); }, {tmp.str("a.pgw"), "6 numbers"});
    write_text(tmp.str("a.pgw"), "1\n0\n0\n-1\n16.3\nforty-eight\n");
    expect_error([&] { host::imagery::PlainImageSource::from_world_file(png); }, {tmp.str("a.pgw"), "forty-eight"});
    write_text(tmp.str("a.pgw"), "1e-5\n0\n0\n-1e-5\n16.3\n48.2\n");
    expect_error([&] { host::imagery::PlainImageSource::from_world_file(png, "EPSG:999999"); },
                 {png, "unknown CRS", "EPSG:999999"});
    expect_error([&] { host::imagery::PlainImageSource::from_world_file(png, "no such crs"); }, {png, "unknown CRS"});
    write_text(tmp.str("a.pgw"), "0\n0\n0\n0\n16.3\n48.2\n");
    expect_error([&] { host::imagery::PlainImageSource::from_world_file(png); }, {png, "degenerate"});
    const std::string json = tmp.str("sat_lanes.json");
    write_text(json, R"({"tile": "x"})");
    expect_error([&] { host::imagery::aerial_lanes_corner(json); }, {json, "corner_lat_lon"});
}

// Big-endian u32, and the PNG chunk CRC (CRC-32, as zlib's).
void put_be32(std::string& s, uint32_t v) {
    for (int shift = 24; shift >= 0; shift -= 8) s.push_back(char((v >> shift) & 0xff));
}
uint32_t png_crc(const std::string& bytes) {
    uint32_t c = 0xffffffffu;
    for (unsigned char b : bytes) {
        c ^= b;
        for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
    }
    return c ^ 0xffffffffu;
}
void put_chunk(std::string& png, const std::string& type, const std::string& data) {
    put_be32(png, uint32_t(data.size()));
    png += type + data;
    put_be32(png, png_crc(type + data));
}

// Issue 28: a header's claimed size is refused before anything of that size is allocated (an RGB decode of
// 10^6 x 10^6 px would be 3 TB; a bad_alloc or an OpenCV refusal would not say why).
// An empty GeoTIFF of w x h px in UTM 33N, pixels px_x by px_y metres, with the creation options given.
GDALDatasetUniquePtr create_utm_tif(const std::string& path, int w, int h, std::vector<const char*> opts, double px_x,
                                    double px_y) {
    GDALAllRegister();
    opts.push_back(nullptr);
    GDALDriver* gtiff = GetGDALDriverManager()->GetDriverByName("GTiff");
    GDALDatasetUniquePtr ds(gtiff->Create(path.c_str(), w, h, 3, GDT_Byte, const_cast<char**>(opts.data())));
    if (!ds) return ds;
    double gt[6] = {500000.0, px_x, 0.0, 5000000.0, 0.0, -px_y};
    ds->SetGeoTransform(gt);
    OGRSpatialReference srs;
    srs.SetFromUserInput("EPSG:32633");
    ds->SetSpatialRef(&srs);
    return ds;
}

TEST(ImageryErrors, HugeClaimedSizesAreRefusedBeforeAllocating) {
    TempDir tmp;
    // A PNG whose IHDR claims 10^6 x 10^6 RGB px, followed by a few bytes of (invalid) image data.
    std::string png = "\x89PNG\r\n\x1a\n", ihdr;
    put_be32(ihdr, 1000000);
    put_be32(ihdr, 1000000);
    ihdr += std::string("\x08\x02\x00\x00\x00", 5);
    put_chunk(png, "IHDR", ihdr);
    put_chunk(png, "IDAT", std::string("\x78\x9c\x03\x00\x00\x00\x00\x01", 8));
    put_chunk(png, "IEND", "");
    const std::string huge_png = tmp.str("huge.png");
    std::ofstream(huge_png, std::ios::binary) << png;
    write_text(tmp.str("huge.pgw"), "1e-5\n0\n0\n-1e-5\n16.3\n48.2\n");
    expect_error([&] { host::imagery::PlainImageSource::from_world_file(huge_png); },
                 {huge_png, "claims 1000000 x 1000000 px"});
    expect_error(
        [&] {
            host::imagery::PlainImageSource::from_corners(huge_png, {16.3, 48.1}, {16.4, 48.2});
        },
        {huge_png, "claims 1000000 x 1000000 px"});

    // A 182-byte TIFF (found by fuzz_image) whose header GDAL refuses (a negative strip offset) while OpenCV's TIFF
    // reader allocated the 16392 x 55297 RGB px it claims (2.7 GB) before reading a byte of it.
    const std::string bad_tiff(
        "\x49\x49\x2a\x00\x08\x00\x00\x00\x0d\x00\x00\x01\x03\x00\x01\x00\x00\x00\x08\x40\x00\x00\x01\x01"
        "\x03\x00\x01\x00\x00\x00\x01\xd8\x00\x00\x02\x01\x03\x00\x03\x00\x00\x00\xaa\x00\x00\x00\x03\x01"
        "\x03\x00\x01\x00\x00\x00\xf6\xff\xff\xff\x06\x01\x03\x00\x01\x00\x00\x00\x02\x00\x00\x00\x11\x01"
        "\x04\x00\x01\x00\x00\x00\x18\x01\x00\x00\x15\x01\x03\x00\x01\x00\x00\x00\x03\x00\x00\x00\x16\x01"
        "\x03\x00\x01\x00\x00\x00\x08\x00\x00\x00\x17\x01\x04\x00\x01\x00\x00\x00\x03\x00\x00\x01\x1c\xc0"
        "\x00\x00\x01\x00\x00\x00\x01\x00\x00\x00\x0e\x83\x0c\x00\x03\x00\x00\x00\xb0\x00\x00\x00\x82\x84"
        "\x0c\x00\x06\x00\x00\x00\xc8\x00\x00\x00\xaf\x87\x03\x00\x10\x00\x00\x00\xf8\x00\x00\x00\x00\x00"
        "\x00\x00\x08\x00\x08\x00\x08\x00\xfa\x4a\x9a\x18\x68\xb8",
        182);
    // Such bytes as a plain image with its world file: refused before anything is decoded.
    const auto expect_header_refused = [&](const std::string& stem, const std::string& bytes) {
        const std::string path = tmp.str(stem + ".png");
        std::ofstream(path, std::ios::binary) << bytes;
        write_text(tmp.str(stem + ".pgw"), "1e-5\n0\n0\n-1e-5\n16.3\n48.2\n");
        expect_error([&] { host::imagery::PlainImageSource::from_world_file(path); }, {path, "header does not read"});
    };
    expect_header_refused("claims", bad_tiff);

    // 151 bytes that GDAL's CTable2 driver (a PROJ grid format) took for a raster and allocated 1.8 GB for while
    // only probing the header (found by fuzz_image): plain images open with the image drivers only.
    const std::string ctable(
        "\x43\x54\x41\x42\x4c\x45\x20\x56\x32\x76\x2f\x49\x73\x49\x73\x69\x73\x43\x75\x62\x65\xdc\x5c\xdc"
        "\xdc\xdc\xdc\xdc\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\x36\xff\xff\xff\xff\xff\xff"
        "\xff\xff\xff\xff\xff\x00\xb1\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff"
        "\xff\xff\xdc\xdc\xdd\xdc\xdc\x0d\x49\x48\x54\x52\x00\x00\x00\x04\x00\x00\x73\x43\x3c\x56\x52\x54"
        "\x44\x61\x74\x61\x73\x65\x74\x00\x04\x00\x00\x00\x04\x42\xb1\xc1\x15\xa3\xdb\xda\xc1\x04\x3a\x52"
        "\x47\x6c\x2d\x8e\xe8\xc3\x7f\x1f\xae\x7d\x73\x0d\x49\x48\x44\x48\x44\x52\x00\x00\x00\x04\x00\x00"
        "\x08\x00\x00\x00\x00\x60\x82",
        151);
    expect_header_refused("ctable", ctable);

    // A GeoTIFF of 10^6 x 10^6 px, its tiles never written (sparse, about 1 MB on disk).
    const std::string huge_tif = tmp.str("huge.tif");
    ASSERT_TRUE(create_utm_tif(
        huge_tif, 1000000, 1000000,
        {"TILED=YES", "BLOCKXSIZE=4096", "BLOCKYSIZE=4096", "COMPRESS=DEFLATE", "SPARSE_OK=TRUE", "BIGTIFF=YES"}, 0.1,
        0.1));
    expect_error([&] { host::imagery::GeoTiffSource s(huge_tif); }, {huge_tif, "claims 1000000 x 1000000 px"});

    // Tiles of 20000 x 20000 px: a 400 MB block per band that GDAL would allocate on the first read (fuzz_geotiff).
    const std::string block_tif = tmp.str("blocks.tif");
    ASSERT_TRUE(create_utm_tif(block_tif, 40000, 40000,
                               {"TILED=YES", "BLOCKXSIZE=20000", "BLOCKYSIZE=20000", "SPARSE_OK=TRUE", "BIGTIFF=YES"},
                               0.1, 0.1));
    expect_error([&] { host::imagery::GeoTiffSource s(block_tif); }, {block_tif, "blocks of 20000 x 20000 px"});
}

// Found by tests/fuzz (fuzz_geotiff): pixels 5,000 times narrower than tall put a 16 x 16 px request at 1 m onto
// 80,000 source columns and 16 rows, at decimation 1 (chosen by the rows' scale); cv::remap asserted on the
// buffer's width (cv::Exception, not an imagery error) and other such headers made 1.46 GB buffers. The read is now
// averaged coarser along the long side: a constant raster reads back the constant.
TEST(ImageryErrors, ReadsOfSkewedPixelsAreBoundedNotAsserted) {
    TempDir tmp;
    const std::string path = tmp.str("skewed.tif");
    {
        GDALDatasetUniquePtr ds = create_utm_tif(path, 200000, 100, {"TILED=YES", "COMPRESS=DEFLATE"}, 0.0002, 1.0);
        ASSERT_TRUE(ds);
        for (int b = 1; b <= 3; ++b) ASSERT_EQ(ds->GetRasterBand(b)->Fill(90.0 + b), CE_None);
    }
    host::imagery::GeoTiffSource src(path);
    const auto b = src.bounds_wgs84();
    const host::geo::LocalFrame frame({0.5 * (b.min_lat_deg + b.max_lat_deg), 0.5 * (b.min_lon_deg + b.max_lon_deg)});
    const auto r = src.read(host::imagery::OutputGrid::local_rect(frame, {-8.0, 8.0}, 1.0, 16, 16));
    ASSERT_TRUE(r) << r.reason;
    ASSERT_EQ(r.image->size(), cv::Size(16, 16));
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) EXPECT_EQ(r.image->at<cv::Vec3b>(y, x), cv::Vec3b(91, 92, 93)) << x << ", " << y;
}

// Found by tests/fuzz (fuzz_geotiff): a 502-byte GeoTIFF whose keys name EPSG:4368 ("REGVEN (geocentric)") as a
// geographic CRS crashed PROJ 9.1 (SEGV) when the transformation to WGS84 was made; now refused before.
TEST(ImageryErrors, GeocentricCrsIsRefusedBeforeProjSeesIt) {
    static const unsigned char kTiff[] = {
        0x49, 0x49, 0x2a, 0x00, 0x08, 0x00, 0x00, 0x00, 0x0d, 0x00, 0x00, 0x01, 0x03, 0x00, 0x01, 0x00, 0x00, 0x00,
        0x08, 0x00, 0x00, 0x00, 0x01, 0x01, 0x03, 0x00, 0x01, 0x00, 0x00, 0x00, 0x08, 0x00, 0x00, 0x00, 0x02, 0x01,
        0x03, 0x00, 0x03, 0x00, 0x00, 0x00, 0xaa, 0x00, 0x00, 0x00, 0x03, 0x01, 0x03, 0x00, 0x01, 0x00, 0x00, 0x00,
        0x01, 0x00, 0x00, 0x00, 0x06, 0x01, 0x03, 0x00, 0x01, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x11, 0x01,
        0x04, 0x00, 0x01, 0x00, 0x00, 0x00, 0x18, 0x01, 0x00, 0x00, 0x15, 0x01, 0x03, 0x00, 0x01, 0x00, 0x00, 0x00,
        0x03, 0x00, 0x00, 0x00, 0x16, 0x01, 0x03, 0x00, 0x01, 0x00, 0x00, 0x00, 0x08, 0x00, 0x00, 0x00, 0xe9, 0xf8,
        0x04, 0x00, 0x01, 0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0x00, 0x1c, 0x01, 0x03, 0x00, 0x01, 0x00, 0x00, 0x00,
        0x01, 0x00, 0x00, 0x00, 0x0e, 0x83, 0x0c, 0x00, 0x03, 0x00, 0x00, 0x00, 0xb0, 0x01, 0x00, 0x00, 0x82, 0x84,
        0x0c, 0x00, 0x06, 0x00, 0x00, 0x00, 0xc8, 0x00, 0x00, 0x00, 0xaf, 0x87, 0x03, 0x00, 0x10, 0x00, 0x00, 0x00,
        0xf8, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x08, 0x00, 0x08, 0x00, 0x08, 0x00, 0x2d, 0x43, 0x1c, 0xeb,
        0xe2, 0x33, 0x1a, 0x3f, 0x2d, 0x43, 0x1c, 0xeb, 0xe2, 0x36, 0x1a, 0x3f, 0x00, 0x49, 0x49, 0x2a, 0x00, 0x08,
        0x16, 0x00, 0x00, 0xbd, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
        0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0xfe, 0x27, 0x40, 0xcd, 0xcc,
        0xcc, 0xcc, 0xcc, 0x0c, 0x48, 0x40, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x01, 0x00, 0x01, 0x00,
        0x00, 0x00, 0x03, 0x00, 0x00, 0x04, 0x00, 0x00, 0x01, 0x00, 0x02, 0x00, 0x01, 0x04, 0x00, 0x00, 0x01, 0x00,
        0x01, 0x00, 0x00, 0x08, 0x00, 0x00, 0x01, 0x00, 0x10, 0x11, 0x50, 0xe6, 0x00, 0x1e, 0xa0, 0x00, 0x6e, 0xbe,
        0x3c, 0x8c, 0xdc, 0x5a, 0x4c, 0x05, 0x78, 0xc8, 0x18, 0x96, 0xe6, 0x36, 0xb4, 0x04, 0x54, 0xd2, 0x22, 0x72,
        0x0a, 0x5a, 0xaa, 0x28, 0x78, 0xc8, 0x46, 0x96, 0xe6, 0x64, 0xb4, 0x04, 0x82, 0xd2, 0x22, 0xa0, 0xf0, 0x40,
        0xbe, 0x0e, 0x5e, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3,
        0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3,
        0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3,
        0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0xb3, 0x01, 0x00, 0x00, 0x00, 0x03, 0x00, 0x00, 0x00, 0x16, 0xb3, 0xb3,
        0x01, 0x03, 0x00, 0x01, 0x00, 0x00, 0x00, 0x08, 0x00, 0x00, 0x00, 0x17, 0x01, 0x04, 0x00, 0x01, 0x00, 0x00,
        0x00, 0xc0, 0x00, 0x00, 0x00, 0x1c, 0x01, 0x03, 0x00, 0x01, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x0e,
        0x83, 0x0c, 0x00, 0x03, 0x00, 0x00, 0x00, 0xb0, 0x01, 0x00, 0x00, 0x82, 0x84, 0x0c, 0x00, 0x06, 0x00, 0x00,
        0x00, 0xc8, 0x00, 0x00, 0x00, 0xaf, 0x87, 0x03, 0x00, 0x10, 0x00, 0x00, 0x00, 0xf8, 0x00, 0x00, 0x00, 0x00,
        0x00, 0xd2, 0x22, 0x72, 0xf0, 0x40, 0x90, 0x0e, 0x5e, 0xae, 0x46, 0x96, 0xe6, 0x64, 0xb4, 0x04, 0x82, 0xd2,
        0x22, 0xa0, 0xf0, 0x40, 0xbe, 0x0e, 0x5e, 0xdc, 0x2c, 0x7c, 0xfa, 0x4a, 0x9a, 0x18, 0x68, 0xb8};
    TempDir tmp;
    const std::string path = tmp.str("geocentric.tif");
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(kTiff), sizeof kTiff);
    expect_error([&] { host::imagery::GeoTiffSource s(path); }, {path, "geocentric"});
}

TEST(ImageryErrors, SlippyBadInputs) {
    TempDir tmp;
    const std::string missing = tmp.str("no-tiles-here");
    expect_error([&] { host::imagery::SlippyTileSource s(missing); }, {missing, "not found"});
    std::filesystem::create_directories(tmp.str("empty/17/3"));
    write_text(tmp.str("empty/17/3/readme.txt"), "x");
    expect_error([&] { host::imagery::SlippyTileSource s(tmp.str("empty")); }, {tmp.str("empty"), "no z/x/y"});
}

TEST(ImageryErrors, BadOutputGrid) {
    cv::Mat img = pattern(16, 16);
    host::imagery::PlainImageSource src(img, {16.0, 1e-5, 0.0, 48.0, 0.0, -1e-5}, "EPSG:4326", "memory");
    host::imagery::OutputGrid grid = host::imagery::OutputGrid::web_mercator_tile(10, 1, 1);
    grid.width_px = 0;
    expect_error([&] { src.read(grid); }, {"output grid"});
}

}  // namespace
