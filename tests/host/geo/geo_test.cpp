#include "host/geo/geo.h"

#include <gtest/gtest.h>

#include <random>

using host::geo::LatLon;
using host::geo::LocalFrame;

TEST(LocalFrame, OriginMapsToZero) {
    const LocalFrame f({48.137, 11.575});
    const Eigen::Vector2d p = f.to_local({48.137, 11.575});
    EXPECT_NEAR(p.x(), 0.0, 1e-9);
    EXPECT_NEAR(p.y(), 0.0, 1e-9);
}

TEST(LocalFrame, RoundTripWithinOneMillimetreOverTwentyKilometres) {
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> d(-0.2, 0.2);  // ~22 km in latitude
    for (const LatLon o : {LatLon{48.137, 11.575}, LatLon{-33.86, 151.2}, LatLon{64.1, -21.9}, LatLon{0.0, 0.0}}) {
        const LocalFrame f(o);
        for (int i = 0; i < 200; ++i) {
            const LatLon p{o.lat_deg + d(rng), o.lon_deg + d(rng)};
            const LatLon q = f.to_wgs84(f.to_local(p));
            EXPECT_LT(host::geo::geodesic_distance_m(p, q), 1e-3);
        }
    }
}

TEST(LocalFrame, DistancesAreTrueToScaleNearTheOrigin) {
    // Conformal projection centred on the region: a 5 km baseline keeps its geodesic length within 1 cm.
    const LocalFrame f({47.14, 9.52});
    const LatLon a{47.14, 9.52}, b{47.18, 9.57};
    const double planar = (f.to_local(b) - f.to_local(a)).norm();
    EXPECT_NEAR(planar, host::geo::geodesic_distance_m(a, b), 0.01);
}

TEST(LocalFrame, NorthIsPlusY) {
    const LocalFrame f({40.0, -105.0});
    const Eigen::Vector2d n = f.to_local({40.001, -105.0});
    EXPECT_NEAR(n.x(), 0.0, 1e-6);
    EXPECT_NEAR(n.y(), 111.03, 0.05);  // one millidegree of latitude at 40 N
}

TEST(Utm, KnownPointAndRoundTrip) {
    // On the equator at a central meridian: exactly (500000, 0).
    const auto e = host::geo::to_utm({0.0, -105.0 + 1e-12});
    EXPECT_EQ(e.zone, 13);
    EXPECT_NEAR(e.easting_m, 500000.0, 1e-6);
    EXPECT_NEAR(e.northing_m, 0.0, 1e-6);
    // A published conversion (AGI STK Connect manual): 33.5 N 74.75 E -> 43S 476779 3706747.
    const auto u = host::geo::to_utm({33.5, 74.75});
    EXPECT_EQ(u.zone, 43);
    EXPECT_TRUE(u.northp);
    EXPECT_NEAR(u.easting_m, 476779.0, 1.0);
    EXPECT_NEAR(u.northing_m, 3706747.0, 1.0);
    const LatLon back = host::geo::from_utm(u);
    EXPECT_LT(host::geo::geodesic_distance_m(back, {33.5, 74.75}), 1e-3);
}

TEST(Tmerc, ParsesUtmAndTmercStrings) {
    const auto t = host::geo::parse_proj_tmerc("+proj=utm +zone=32 +ellps=WGS84");
    EXPECT_DOUBLE_EQ(t.lon0_deg, 9.0);
    EXPECT_DOUBLE_EQ(t.k0, 0.9996);
    const auto p = host::geo::tmerc_forward(t, {48.0, 11.0});
    const auto u = host::geo::to_utm({48.0, 11.0}, 32);
    EXPECT_NEAR(p.x(), u.easting_m, 1e-3);
    EXPECT_NEAR(p.y(), u.northing_m, 1e-3);
    const auto q = host::geo::parse_proj_tmerc("+proj=tmerc +lat_0=48.1 +lon_0=11.6 +k=1 +x_0=0 +y_0=0");
    const auto o = host::geo::tmerc_forward(q, {48.1, 11.6});
    EXPECT_NEAR(o.norm(), 0.0, 1e-6);
    const LatLon r = host::geo::tmerc_reverse(q, {1234.5, -987.0});
    EXPECT_LT((host::geo::tmerc_forward(q, r) - Eigen::Vector2d(1234.5, -987.0)).norm(), 1e-6);
    EXPECT_THROW(host::geo::parse_proj_tmerc("+proj=lcc +lat_1=1"), host::geo::Error);
    // A zone far outside int (found by tests/fuzz, fuzz_apollo: its cast was undefined behaviour), and its edges.
    for (const char* zone : {"1.7e83", "-1e300", "nan", "0", "61", "0.5"})
        EXPECT_THROW(host::geo::parse_proj_tmerc(std::string("+proj=utm +zone=") + zone), host::geo::Error) << zone;
    EXPECT_NEAR(host::geo::parse_proj_tmerc("+proj=utm +zone=60").lon0_deg, 177.0, 1e-12);
    // GeographicLib's own exception for these escaped the OpenDRIVE reader (found by tests/fuzz, fuzz_opendrive).
    for (const char* bad :
         {"+proj=tmerc +k=0", "+proj=tmerc +k_0=-1", "+proj=tmerc +lat_0=95", "+proj=tmerc +lon_0=nan"})
        EXPECT_THROW(host::geo::parse_proj_tmerc(bad), host::geo::Error) << bad;
}

TEST(WebMercator, TileCornersAndZoom) {
    namespace wm = host::geo::web_mercator;
    // Pixel (0,0) at zoom 0 is the north-west corner of the world.
    const LatLon nw = wm::from_pixel({0, 0}, 0);
    EXPECT_NEAR(nw.lon_deg, -180.0, 1e-9);
    EXPECT_NEAR(nw.lat_deg, 85.0511287798, 1e-8);
    // Munich at zoom 19: tile 279001 / 181951 by the OSM wiki's slippy-map formula
    // (x = (lon + 180) / 360 * 2^z, y = (1 - asinh(tan(lat)) / pi) / 2 * 2^z).
    const Eigen::Vector2d px = wm::to_pixel({48.137, 11.575}, 19);
    EXPECT_EQ(static_cast<int>(px.x() / 256), 279001);
    EXPECT_EQ(static_cast<int>(px.y() / 256), 181951);
    const LatLon back = wm::from_pixel(px, 19);
    EXPECT_NEAR(back.lat_deg, 48.137, 1e-10);
    EXPECT_NEAR(wm::ground_m_per_px(0.0, 0), 156543.03392804097, 1e-6);
    // 0.25 m/px at 48 N needs zoom 19 (0.199 m/px); zoom 18 gives 0.399 m/px.
    EXPECT_EQ(wm::zoom_for_gsd(48.137, 0.25), 19);
    EXPECT_THROW(wm::forward({89.0, 0.0}), host::geo::Error);
}

TEST(LocalFrame, RejectsInvalidCoordinates) {
    EXPECT_THROW(LocalFrame({91.0, 0.0}), host::geo::Error);
    const LocalFrame f({10.0, 10.0});
    EXPECT_THROW(f.to_local({std::nan(""), 0.0}), host::geo::Error);
}

#include "host/geo/tile.h"

TEST(TileGeometry, NorthUpCornersAndRoundTrip) {
    host::geo::TileGeometry t;
    t.centre_local = {100.0, 200.0};
    // North-up: the top-left corner is 32 m west and 32 m north of the centre.
    const Eigen::Vector2d tl = t.pixel_to_local(0, 0);
    EXPECT_NEAR(tl.x(), 68.0, 1e-12);
    EXPECT_NEAR(tl.y(), 232.0, 1e-12);
    const Eigen::Vector2d px = t.local_to_pixel({110.0, 190.0});
    EXPECT_NEAR(px.x(), 168.0, 1e-12);
    EXPECT_NEAR(px.y(), 168.0, 1e-12);
}

TEST(TileGeometry, RotatedTileMapsItsAxisAlongTheHeading) {
    host::geo::TileGeometry t;
    t.heading_rad = M_PI / 2;  // +u points north
    const Eigen::Vector2d right = t.pixel_to_local(256, 128) - t.centre_local;
    EXPECT_NEAR(right.x(), 0.0, 1e-12);
    EXPECT_NEAR(right.y(), 32.0, 1e-12);
    const Eigen::Vector2d up = t.pixel_to_local(128, 0) - t.centre_local;  // image up = west
    EXPECT_NEAR(up.x(), -32.0, 1e-12);
    EXPECT_NEAR(up.y(), 0.0, 1e-12);
    for (double h : {0.3, -2.0, 3.1}) {
        t.heading_rad = h;
        const Eigen::Vector2d q = t.local_to_pixel(t.pixel_to_local(17.25, 240.5));
        EXPECT_NEAR(q.x(), 17.25, 1e-9);
        EXPECT_NEAR(q.y(), 240.5, 1e-9);
    }
}
