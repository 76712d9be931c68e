// The readers on the real files in ../shared/data/hdmaps: counts pinned, lengths within tolerances, and every
// map through GeoJSON and back.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "host/hdmap/io.h"
#include "test_util.h"

namespace hm = host::hdmap;
using hdmap_test::hdmaps_dir;

namespace {

const std::string kPit = "/argoverse2/log_map_archive_7fab2350-7eaf-3b7e-a39d-6937a4c1bede____PIT_city_47896.json";
const std::string kAtx = "/argoverse2/log_map_archive_0a1e6f0a-1817-4a98-b02e-db8c9327d151__ATX.json";
const std::string kMia = "/argoverse2/log_map_archive_dummy_log_map_v2_gs1B8ZCv7DMi8cMt5aN5rSYjQidJXvGP__MIA.json";
const std::string kKarlsruhe = "/lanelet2-karlsruhe/mapping_example.osm";
const std::string kBorregas = "/apollo-borregas/base_map.txt";
const std::string kMunich = "/opendrive-munich-mona/MONAEast.xodr";

#define SKIP_IF_ABSENT(rel) \
    if (!std::filesystem::exists(hdmaps_dir() + rel)) GTEST_SKIP() << "needs ../shared/data/hdmaps" << rel << ": absent"

std::map<hm::BoundaryType, int> type_counts(const hm::Map& map) {
    std::map<hm::BoundaryType, int> c;
    for (const auto& b : map.boundaries) ++c[b.type];
    return c;
}

void summary(const std::string& name, const hm::Map& map) {
    std::printf("%s: %zu lanes, %zu boundaries, lane length %.1f m, boundary length %.1f m, origin %.6f %.6f\n",
                name.c_str(), map.lanes.size(), map.boundaries.size(), hdmap_test::total_lane_length_m(map),
                map.total_boundary_length_m(), map.crs.origin.lat_deg, map.crs.origin.lon_deg);
    for (const auto& [t, n] : type_counts(map)) std::printf("  %s %d\n", std::string(hm::to_string(t)).c_str(), n);
    int succ = 0;
    for (const auto& l : map.lanes) succ += static_cast<int>(l.successors.size());
    std::printf("  successors %d\n", succ);
}

void geojson_round_trip(const hm::Map& map, const std::string& name) {
    const std::string path = hdmap_test::temp_path(name + ".geojson");
    hm::write_geojson(map, path);
    const hm::Map back = hm::read_geojson(path);
    EXPECT_NEAR(back.crs.origin.lat_deg, map.crs.origin.lat_deg, 1e-12);
    EXPECT_NEAR(back.crs.origin.lon_deg, map.crs.origin.lon_deg, 1e-12);
    hdmap_test::expect_same_boundaries(map, back, 1e-3);
    ASSERT_EQ(back.lanes.size(), map.lanes.size());
    for (std::size_t i = 0; i < map.lanes.size(); ++i) {
        EXPECT_EQ(back.lanes[i].left, map.lanes[i].left);
        EXPECT_EQ(back.lanes[i].right, map.lanes[i].right);
        EXPECT_EQ(back.lanes[i].successors, map.lanes[i].successors);
        EXPECT_EQ(back.lanes[i].centerline_local.size(), map.lanes[i].centerline_local.size());
    }
    std::filesystem::remove(path);
}

double geo_utm_easting(const hm::Map& map) { return host::geo::to_utm(map.crs.origin).easting_m; }

// The WGS84 box of every boundary point.
struct Box {
    double lat0 = 90, lat1 = -90, lon0 = 180, lon1 = -180;
};
Box wgs84_box(const hm::Map& map) {
    Box b;
    const auto frame = map.frame();
    for (const auto& bd : map.boundaries) {
        for (const auto& p : bd.points_local) {
            const auto ll = frame.to_wgs84(p);
            b.lat0 = std::min(b.lat0, ll.lat_deg), b.lat1 = std::max(b.lat1, ll.lat_deg);
            b.lon0 = std::min(b.lon0, ll.lon_deg), b.lon1 = std::max(b.lon1, ll.lon_deg);
        }
    }
    return b;
}

double class_length_m(const hm::Map& map, std::optional<hm::LaneClass> cls) {
    double total_m = 0.0;
    for (const auto& b : map.boundaries) {
        if (b.lane_class() == cls) total_m += b.length_m();
    }
    return total_m;
}

// UTM point scale at easting e_m (the first terms of the series; 1e-7 accurate within 200 km of the meridian).
double utm_scale(double e_m) {
    const double x = (e_m - 500000.0) / 0.9996 / 6371000.0;
    return 0.9996 * (1.0 + x * x / 2.0 + x * x * x * x / 24.0);
}

}  // namespace

// Source lengths are UTM metres (scale k); ours are true local metres: ratio 1/k. The reference lengths below
// are the sums computed from the JSON with a plain Python loop (left boundaries: 3236.32 m, 1408.93 m).
TEST(Argoverse2, PittsburghCountsLengthsAndPlace) {
    SKIP_IF_ABSENT(kPit);
    const hm::Map map = hm::read_argoverse2(hdmaps_dir() + kPit);
    summary("PIT", map);
    EXPECT_EQ(map.lanes.size(), 183u);
    EXPECT_EQ(map.boundaries.size(), 328u);  // 366 lane sides, 38 shared by two lanes
    auto types = type_counts(map);
    EXPECT_EQ(types[hm::BoundaryType::kWhiteBroken], 12);
    EXPECT_EQ(types[hm::BoundaryType::kWhiteSolid], 24);
    EXPECT_EQ(types[hm::BoundaryType::kYellowSolid], 22);
    EXPECT_EQ(types[hm::BoundaryType::kNone], 270);
    double left_m = 0.0;
    for (const auto& l : map.lanes) left_m += map.boundaries[static_cast<std::size_t>(l.left.at(0))].length_m();
    const double k = utm_scale(geo_utm_easting(map));
    EXPECT_NEAR(left_m * k, 3236.32, 0.05);
    EXPECT_NEAR(hdmap_test::total_lane_length_m(map), 3.2e3, 0.05e3);
    // SOURCE.txt: lat 40.4615..40.4639, lon -79.9532..-79.9496.
    const Box box = wgs84_box(map);
    EXPECT_NEAR(box.lat0, 40.4615, 1e-4);
    EXPECT_NEAR(box.lat1, 40.4639, 1e-4);
    EXPECT_NEAR(box.lon0, -79.9532, 1e-4);
    EXPECT_NEAR(box.lon1, -79.9496, 1e-4);
    geojson_round_trip(map, "pit");
}

TEST(Argoverse2, AustinCountsAndLengths) {
    SKIP_IF_ABSENT(kAtx);
    const hm::Map map = hm::read_argoverse2(hdmaps_dir() + kAtx);
    summary("ATX", map);
    EXPECT_EQ(map.lanes.size(), 71u);
    EXPECT_EQ(map.boundaries.size(), 121u);
    auto types = type_counts(map);
    EXPECT_EQ(types[hm::BoundaryType::kYellowBroken], 14);
    EXPECT_EQ(types[hm::BoundaryType::kDoubleYellow], 2);
    double left_m = 0.0;
    for (const auto& l : map.lanes) left_m += map.boundaries[static_cast<std::size_t>(l.left.at(0))].length_m();
    EXPECT_NEAR(left_m * utm_scale(geo_utm_easting(map)), 1408.93, 0.05);
    const Box box = wgs84_box(map);  // SOURCE.txt: lat 30.2863..30.2881 lon -97.7451..-97.7440
    EXPECT_NEAR(box.lat0, 30.2863, 1e-4);
    EXPECT_NEAR(box.lat1, 30.2881, 1e-4);
    EXPECT_NEAR(box.lon0, -97.7451, 1e-4);
    EXPECT_NEAR(box.lon1, -97.7440, 1e-4);
    geojson_round_trip(map, "atx");
}

TEST(Argoverse2, MiamiCountsAndLengths) {
    SKIP_IF_ABSENT(kMia);
    const hm::Map map = hm::read_argoverse2(hdmaps_dir() + kMia);
    EXPECT_EQ(map.lanes.size(), 3u);
    EXPECT_EQ(map.boundaries.size(), 6u);
    EXPECT_NEAR(hdmap_test::total_lane_length_m(map), 63.5, 0.5);
    EXPECT_NEAR(map.crs.origin.lat_deg, 25.7735, 1e-3);  // Miami downtown
    geojson_round_trip(map, "mia");
}

TEST(Argoverse2, CityFromFileName) {
    EXPECT_EQ(hm::av2_city_from_filename("/a/log_map_archive_x____PIT_city_47896.json")->code, "PIT");
    EXPECT_EQ(hm::av2_city_from_filename("x__ATX.json")->code, "ATX");
    EXPECT_FALSE(hm::av2_city_from_filename("log_map_archive_x.json"));
    EXPECT_THROW(hm::read_argoverse2(hdmaps_dir() + "/argoverse2/no_city.json"), hm::Error);
}

// Reference figures from a Python pass over the XML: 618 ways bound lanelets, 56 more painted lines; 118
// dashed, 61 solid, 3 mixed painted lines; ~4.1 km of painted line (4138 m with the 5 untyped ones).
TEST(Lanelet2, KarlsruheCountsAndLengths) {
    SKIP_IF_ABSENT(kKarlsruhe);
    const hm::Map map = hm::read_lanelet2(hdmaps_dir() + kKarlsruhe);
    summary("Karlsruhe", map);
    EXPECT_EQ(map.lanes.size(), 371u);
    EXPECT_EQ(map.boundaries.size(), 674u);
    auto types = type_counts(map);
    EXPECT_EQ(types[hm::BoundaryType::kWhiteBroken], 118);
    EXPECT_EQ(types[hm::BoundaryType::kWhiteSolid], 64);
    EXPECT_EQ(types[hm::BoundaryType::kNone], 101);
    EXPECT_EQ(types[hm::BoundaryType::kCurb], 351);
    const double painted_m =
        class_length_m(map, hm::LaneClass::kWhiteBroken) + class_length_m(map, hm::LaneClass::kWhiteSolid);
    std::printf("  painted %.1f m\n", painted_m);
    EXPECT_NEAR(painted_m, 4110.8, 2.0);  // Python: 4138 m minus the 5 untyped lines (unknown)
    const Box box = wgs84_box(map);       // SOURCE.txt bbox of all nodes: lat 49.00179..49.01115
    EXPECT_GE(box.lat0, 49.00178);
    EXPECT_LE(box.lat1, 49.01116);
    int with_successor = 0;
    for (const auto& l : map.lanes) with_successor += !l.successors.empty();
    // Bounds oriented as Lanelet2's loader orients them (geometry::align), B follows A where A's end nodes are B's
    // start nodes: 311 (a Python script of the same rule over the XML agrees; orienting by the left bound's
    // drawing direction alone, as before, gave 249: a centre line shared by opposite lanes runs against one).
    EXPECT_EQ(with_successor, 311);
    geojson_round_trip(map, "karlsruhe");
}

// Apollo lane lengths are UTM 10N metres: their central curves sum to 2728.735 m (Python).
TEST(Apollo, BorregasCountsAndLengths) {
    SKIP_IF_ABSENT(kBorregas);
    const hm::Map map = hm::read_apollo(hdmaps_dir() + kBorregas);
    summary("Borregas", map);
    EXPECT_EQ(map.lanes.size(), 60u);
    EXPECT_EQ(map.boundaries.size(), 120u);
    auto types = type_counts(map);  // SOURCE.txt: DOTTED_WHITE 28, DOUBLE_YELLOW 18, CURB 21, UNKNOWN 53
    EXPECT_EQ(types[hm::BoundaryType::kWhiteBroken], 28);
    EXPECT_EQ(types[hm::BoundaryType::kDoubleYellow], 18);
    EXPECT_EQ(types[hm::BoundaryType::kCurb], 21);
    EXPECT_EQ(types[hm::BoundaryType::kUnknown], 53);
    EXPECT_NEAR(hdmap_test::total_lane_length_m(map) * utm_scale(geo_utm_easting(map)), 2728.735, 0.05);
    const Box box = wgs84_box(map);  // SOURCE.txt: lat 37.4134..37.4174, lon -122.0177..-122.0148
    EXPECT_NEAR(box.lat0, 37.4134, 1e-4);
    EXPECT_NEAR(box.lat1, 37.4174, 1e-4);
    EXPECT_NEAR(box.lon0, -122.0177, 1e-4);
    EXPECT_NEAR(box.lon1, -122.0148, 1e-4);
    int roads = 0;
    for (const auto& l : map.lanes) roads += !l.road_id.empty();
    EXPECT_EQ(roads, 60);
    geojson_round_trip(map, "borregas");
}

// 25 roads, 39 driving lanes (Python: 3481.3 m of lane along s), 76 roadMark records.
TEST(OpenDrive, MunichCountsAndLengths) {
    SKIP_IF_ABSENT(kMunich);
    const hm::Map map = hm::read_opendrive(hdmaps_dir() + kMunich);
    summary("Munich", map);
    EXPECT_EQ(map.lanes.size(), 39u);
    EXPECT_EQ(map.boundaries.size(), 66u);
    auto types = type_counts(map);
    EXPECT_EQ(types[hm::BoundaryType::kWhiteBroken], 20);
    EXPECT_EQ(types[hm::BoundaryType::kWhiteSolid], 32);
    EXPECT_EQ(types[hm::BoundaryType::kNone], 14);
    EXPECT_NEAR(hdmap_test::total_lane_length_m(map), 3467.6, 1.0);
    // SOURCE.txt: approx lat 48.1734..48.1760 from the header's bbox; but road 36 (a line from (-57.2, 50)
    // heading south) lies north of the header's north = -138.5 m and reaches y = +50 m: lat0 + 50 m.
    const Box box = wgs84_box(map);
    EXPECT_NEAR(box.lat0, 48.1734, 5e-4);
    EXPECT_NEAR(box.lat1, 48.17722803371593 + 50.0 / 111216.0, 2e-5);
    EXPECT_NEAR(box.lon0, 11.592, 1e-3);
    EXPECT_NEAR(box.lon1, 11.597, 1e-3);
    geojson_round_trip(map, "munich");
}
