// Road centre lines from GeoJSON. The pinned numbers of the real files come from geojson_reference.py (the json
// module and Vincenty lengths, no project code).
#include "host/osm/geojson.h"
#include "host/tiling/road_network.h"
#include "host/tiling/tiles.h"

#include <gtest/gtest.h>

#include "temp_dir.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <unistd.h>

namespace fs = std::filesystem;
using host::osm::Oneway;
using host::osm::read_geojson_roads;
using host::osm::ReadOptions;

namespace {

const std::string kVegasDir = std::string(SIO_SHARED_DIR) + "/data/imagery/spacenet-vegas";
const std::string kVegasGt = kVegasDir + "/AOI_2_Vegas_img0_ground_truth_randomized.geojson";

struct TempDir : osm_test::TempDir {
    TempDir() : osm_test::TempDir("sio_geojson_test_") {}
};

#define SKIP_WITHOUT(path) \
    if (!fs::exists(path)) GTEST_SKIP() << "needs ../shared/data/imagery/spacenet-vegas: absent"

// The message of the Error that reading `path` throws ("" when it does not throw).
std::string error_of(const std::string& path, const ReadOptions& options = {}) {
    try {
        read_geojson_roads(path, options);
    } catch (const host::osm::Error& e) { return e.what(); }
    return "";
}

std::string collection(const std::string& features) {
    return R"({"type": "FeatureCollection", "features": [)" + features + "]}";
}

std::string line_feature(const std::string& props, const std::string& coords = "[[10.0, 50.0], [10.001, 50.0]]") {
    return R"({"type": "Feature", "properties": )" + props + R"(, "geometry": {"type": "LineString", "coordinates": )" +
           coords + "}}";
}

}  // namespace

TEST(GeojsonRoads, SpacenetVegasGroundTruth) {
    SKIP_WITHOUT(kVegasGt);
    const auto set = read_geojson_roads(kVegasGt);
    ASSERT_EQ(set.roads.size(), 38u);
    EXPECT_TRUE(set.problems.empty());
    std::map<int, int> lanes;
    std::map<std::string, int> classes;
    double total_m = 0.0;
    for (const auto& r : set.roads) {
        ASSERT_TRUE(r.lanes.has_value()) << "road " << r.way_id;
        ++lanes[*r.lanes];
        ++classes[r.highway];
        EXPECT_EQ(r.oneway, Oneway::kNo) << "one_way_ty 2 is two-way";
        EXPECT_EQ(r.node_ids.size(), r.geometry.size());
        total_m += host::osm::length_m(r.geometry);
    }
    EXPECT_EQ(lanes, (std::map<int, int>{{1, 34}, {2, 2}, {3, 2}}));
    EXPECT_EQ(classes, (std::map<std::string, int>{{"primary", 2}, {"unclassified", 36}}));  // road_type 2 and 6
    EXPECT_NEAR(total_m, 4464.014, 0.01);
    // The first feature: road_id 5508 from (-115.16787859711, 36.23856585725).
    EXPECT_EQ(set.roads[0].way_id, 5508);
    EXPECT_DOUBLE_EQ(set.roads[0].geometry[0].lon_deg, -115.16787859711);
    EXPECT_DOUBLE_EQ(set.roads[0].geometry[0].lat_deg, 36.23856585725);
    // Segments meet at shared positions, which become shared nodes: the graph joins them.
    const auto g = host::osm::build_road_graph(set.roads);
    EXPECT_EQ(g.vertices.size(), 72u);
    EXPECT_EQ(g.edges.size(), 93u);
}

TEST(GeojsonRoads, MultiLineStringPartsBecomeRoadsWithOneId) {
    const std::string path = kVegasDir + "/spacenetroads/AOI_2_Vegas_img995.geojson";
    SKIP_WITHOUT(path);
    const auto set = read_geojson_roads(path);
    ASSERT_EQ(set.roads.size(), 26u);  // 25 features, one MultiLineString of 2 parts (feature 15, road_id 23291)
    std::map<std::int64_t, int> per_id;
    for (const auto& r : set.roads) ++per_id[r.way_id];
    EXPECT_EQ(per_id.at(23291), 2);
    double total_m = 0.0;
    for (const auto& r : set.roads) total_m += host::osm::length_m(r.geometry);
    EXPECT_NEAR(total_m, 2403.798, 0.01);
}

TEST(GeojsonRoads, OsmExportKeepsTheKeptClassesAndReadsOsmIds) {
    const std::string path = kVegasDir + "/osm/AOI_2_Vegas_img991.geojson";
    SKIP_WITHOUT(path);
    const auto set = read_geojson_roads(path);
    ASSERT_EQ(set.roads.size(), 14u);          // 11 residential + 3 secondary; stopline and track are not kept
    EXPECT_EQ(set.roads[0].way_id, 14296998);  // "way/14296998"
    EXPECT_EQ(set.roads[0].name, "Harvard Street");
    EXPECT_EQ(set.roads[0].highway, "residential");
    int oneway = 0;
    for (const auto& r : set.roads) {
        EXPECT_FALSE(r.lanes.has_value()) << "lanes \"None\" is absent";
        EXPECT_FALSE(r.width_m.has_value());
        oneway += r.oneway == Oneway::kForward;
    }
    EXPECT_EQ(oneway, 2);
    EXPECT_NE(set.roads.back().name, "None");
    double total_m = 0.0;
    for (const auto& r : set.roads) total_m += host::osm::length_m(r.geometry);
    EXPECT_NEAR(total_m, 2649.454, 0.01);
}

TEST(GeojsonRoads, PropertiesOfEveryJsonTypeAndSharedVertices) {
    TempDir dir;
    const std::string path = dir.write(
        "small.geojson",
        collection(
            line_feature(R"({"highway": "primary", "lanes": 4, "width": 7.5, "oneway": true, "name": "A"})",
                         "[[10.0, 50.0], [10.0, 50.0], [10.001, 50.0], [10.002, 50.0]]") +
            "," + R"({"type": "Feature", "id": "way/77", "properties": null, "geometry": )" +
            R"({"type": "LineString", "coordinates": [[10.001, 50.0], [10.001, 50.001]]}},)" +
            R"({"type": "Feature", "properties": {"name": "a point"}, "geometry": {"type": "Point", "coordinates": [10, 50]}},)" +
            R"({"type": "Feature", "properties": {}, "geometry": null},)" + line_feature(R"({"highway": "footway"})")));
    const auto set = read_geojson_roads(path);
    ASSERT_EQ(set.roads.size(), 2u);
    const auto& a = set.roads[0];
    EXPECT_EQ(a.way_id, 1);  // no id: the feature's position
    EXPECT_EQ(a.highway, "primary");
    EXPECT_EQ(a.lanes, 4);
    ASSERT_TRUE(a.width_m.has_value());
    EXPECT_DOUBLE_EQ(*a.width_m, 7.5);
    EXPECT_EQ(a.oneway, Oneway::kForward);
    EXPECT_EQ(a.geometry.size(), 3u) << "the repeated first position is dropped";
    const auto& b = set.roads[1];
    EXPECT_EQ(b.way_id, 77);
    EXPECT_EQ(b.highway, "road") << "a line without a class is a road of unknown class";
    EXPECT_EQ(b.node_ids.front(), a.node_ids[1]) << "the same position is the same node";
    const auto g = host::osm::build_road_graph(set.roads);
    EXPECT_EQ(g.edges.size(), 3u);  // road a split at the shared node, plus road b
}

TEST(GeojsonRoads, BboxCutsLinesToTheirInsideRuns) {
    TempDir dir;
    const std::string path = dir.write(
        "cut.geojson", collection(line_feature(R"({"highway": "residential"})",
                                               "[[10.0, 50.0], [10.001, 50.0], [10.002, 50.0], [10.003, 50.0], "
                                               "[10.004, 50.0], [10.005, 50.0]]")));
    ReadOptions o;
    o.bbox = host::osm::BBox{49.9, 9.9, 50.1, 10.0025};
    auto set = read_geojson_roads(path, o);
    ASSERT_EQ(set.roads.size(), 1u);
    EXPECT_EQ(set.roads[0].geometry.size(), 3u);
    o.bbox = host::osm::BBox{49.9, 10.0035, 50.1, 10.1};
    set = read_geojson_roads(path, o);
    ASSERT_EQ(set.roads.size(), 1u);
    EXPECT_EQ(set.roads[0].geometry.size(), 2u);
    o.bbox = host::osm::BBox{10.0, 10.0, 11.0, 11.0};
    EXPECT_NE(error_of(path, o).find("inside the area filter"), std::string::npos);
}

TEST(GeojsonRoads, BadInputsGiveOneLineErrorsNamingTheFile) {
    TempDir dir;
    auto expect_error = [](const std::string& path, const std::string& part, const ReadOptions& o = {}) {
        const std::string msg = error_of(path, o);
        EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << msg;
        EXPECT_NE(msg.find(part), std::string::npos) << msg;
        EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    };
    expect_error((fs::temp_directory_path() / "sio-no-such.geojson").string(), "no such file");
    expect_error(dir.write("empty.geojson", ""), "not valid JSON");
    expect_error(dir.write("text.geojson", "roads: 1\n"), "not valid JSON");
    expect_error(dir.write("array.geojson", "[1, 2]"), "not a GeoJSON object");
    expect_error(dir.write("point.geojson", R"({"type": "Point", "coordinates": [1, 2]})"),
                 "is not a FeatureCollection");
    expect_error(dir.write("nofeatures.geojson", R"({"type": "FeatureCollection", "features": 5})"),
                 "without a features array");
    expect_error(dir.write("utm.geojson", R"({"type": "FeatureCollection", "crs": {"type": "name", "properties": )"
                                          R"({"name": "urn:ogc:def:crs:EPSG::32611"}}, "features": []})"),
                 "crs urn:ogc:def:crs:EPSG::32611 is not WGS84");
    expect_error(dir.write("projected.geojson",
                           collection(line_feature("{}", "[[660000.0, 4010000.0], [660010.0, 4010000.0]]"))),
                 "feature 1 (id 1): LineString: position [660000.0,4010000.0] is outside WGS84");
    expect_error(dir.write("strings.geojson", collection(line_feature("{}", R"([["10", "50"], [10, 50]])"))),
                 "is not [lon, lat] numbers");
    expect_error(
        dir.write("badtype.geojson", collection(R"({"type": "Feature", "properties": {}, "geometry": {"type": 5}})")),
        "malformed GeoJSON");
    expect_error(dir.write("nolines.geojson", collection(R"({"type": "Feature", "properties": {}, "geometry": )"
                                                         R"({"type": "Point", "coordinates": [10, 50]}})")),
                 "no road lines");
    // A whole real file cut in the middle.
    if (fs::exists(kVegasGt)) {
        std::ifstream in(kVegasGt, std::ios::binary);
        const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
        expect_error(dir.write("truncated.geojson", bytes.substr(0, bytes.size() / 2)), "truncated or corrupt");
    }
}

TEST(GeojsonRoads, MalformedPropertiesThrowWhenStrictAndAreCollectedWhenLenient) {
    TempDir dir;
    const std::string path = dir.write(
        "props.geojson",
        collection(line_feature(R"({"road_id": 5, "lane_number": "2", "road_type": "5"})") + "," +
                   line_feature(R"({"road_id": 6, "lane_number": "abc", "road_type": "6", "one_way_ty": "1"})") + "," +
                   line_feature(R"({"road_id": 7, "road_type": "9"})") + "," +
                   line_feature(R"({"road_id": 8, "highway": "tertiary"})", R"([[10, 50], [10, "x"]])")));
    const std::string msg = error_of(path);
    EXPECT_EQ(msg, path + ": feature 2 (id 6): lane_number=abc: not a lane count (an integer 1..20)");

    ReadOptions lenient;
    lenient.lenient = true;
    const auto set = read_geojson_roads(path, lenient);
    ASSERT_EQ(set.roads.size(), 3u);  // feature 4's line cannot be read and is dropped
    EXPECT_EQ(set.roads[0].lanes, 2);
    EXPECT_EQ(set.roads[0].highway, "residential");
    EXPECT_FALSE(set.roads[1].lanes.has_value());
    EXPECT_EQ(set.roads[1].oneway, Oneway::kForward);
    EXPECT_EQ(set.roads[2].highway, "road");  // an unknown road_type is no class
    ASSERT_EQ(set.problems.size(), 3u);
    EXPECT_EQ(set.problems[0].way_id, 6);
    EXPECT_EQ(set.problems[0].key, "lane_number");
    EXPECT_EQ(set.problems[1].key, "road_type");
    EXPECT_EQ(set.problems[1].value, "9");
    EXPECT_EQ(set.problems[2].way_id, 8);
    EXPECT_EQ(set.problems[2].key, "LineString");
}

TEST(GeojsonRoads, ReadAnyRoadsPicksTheReaderBySuffix) {
    TempDir dir;
    const std::string geojson = dir.write("r.GeoJSON", collection(line_feature(R"({"highway": "primary"})")));
    EXPECT_EQ(host::osm::read_any_roads(geojson).roads.size(), 1u);
    const std::string osm = dir.write("r.osm", R"(<?xml version="1.0"?><osm version="0.6">
<node id="1" lat="50.0" lon="10.0"/><node id="2" lat="50.0" lon="10.001"/>
<way id="5"><nd ref="1"/><nd ref="2"/><tag k="highway" v="primary"/></way></osm>)");
    const auto set = host::osm::read_any_roads(osm);
    ASSERT_EQ(set.roads.size(), 1u);
    EXPECT_EQ(set.roads[0].way_id, 5);
}

// The point of producing osm::Road: tiling takes GeoJSON roads unchanged (widths from the lane counts).
TEST(GeojsonRoads, VegasRoadsFeedTheTiler) {
    SKIP_WITHOUT(kVegasGt);
    const auto set = read_geojson_roads(kVegasGt);
    const host::geo::LocalFrame frame({36.2389, -115.1689});
    const auto net = host::tiling::make_road_network(set.roads, frame, {});
    ASSERT_EQ(net.roads.size(), 38u);
    std::map<double, int> widths;
    double length_m = 0.0;
    for (const auto& r : net.roads) ++widths[r.width_m], length_m += r.length_m;
    EXPECT_EQ(widths, (std::map<double, int>{{3.5, 34}, {7.0, 2}, {10.5, 2}}));  // lanes x 3.5 m
    EXPECT_NEAR(length_m, 4464.0, 2.0);  // the local frame's scale error is far below this
    host::tiling::TilingConfig tc;
    tc.stride_m = 8.0;
    size_t expected = 0;
    for (const auto& r : net.roads) expected += static_cast<size_t>(std::floor(r.length_m / tc.stride_m)) + 1;
    EXPECT_EQ(host::tiling::place_tiles(net, tc).size(), expected);
}
