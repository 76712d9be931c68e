// The exports (GeoJSON, Lanelet2 OSM) and every reader's handling of bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "host/hdmap/aerial_lanes.h"
#include "host/hdmap/io.h"
#include "host/hdmap/json_writer.h"
#include "test_util.h"

namespace hm = host::hdmap;
using BT = hm::BoundaryType;
using hdmap_test::hdmaps_dir;

namespace {

// A small hand-made map: two lanes between three boundaries, one successor, every type.
hm::Map hand_map() {
    hm::Map map;
    map.crs = host::geo::LocalFrame({37.4154, -122.0163}).crs();
    map.source_crs = "hand-made";
    const BT types[] = {BT::kWhiteSolid,  BT::kWhiteBroken, BT::kDoubleYellow, BT::kYellowBroken,
                        BT::kYellowSolid, BT::kNone,        BT::kCurb,         BT::kUnknown};
    for (int i = 0; i < 8; ++i) {
        hm::Boundary b;
        b.source_id = "b";
        b.source_id += std::to_string(i);
        b.road_id = i < 3 ? "road 7" : "";
        b.type = types[i];
        b.confidence = 0.5 + 0.0625 * i;
        for (int k = 0; k <= 4; ++k) b.points_local.emplace_back(-300.0 + 25.0 * k, 3.5 * i + 0.01 * k * k);
        map.boundaries.push_back(std::move(b));
    }
    for (int i = 0; i < 2; ++i) {
        hm::Lane lane;
        lane.source_id = "lane";
        lane.source_id += std::to_string(i);
        lane.road_id = "road 7";
        lane.left = {i + 1};
        lane.right = {i};
        lane.centerline_local = {{-300.0, 3.5 * i + 1.75}, {-200.0, 3.5 * i + 1.9}};
        map.lanes.push_back(std::move(lane));
    }
    map.lanes[0].successors = {1};
    return map;
}

void write_file(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

// The one-line, file-naming message of every reader failure.
template <class F>
void expect_error_naming(const std::string& path, F read) {
    try {
        read();
        ADD_FAILURE() << "no error for " << path;
    } catch (const hm::Error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find(path), std::string::npos) << msg;
        EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
}

// Boundaries of a matched to b by source_id (the Lanelet2 reader orders lanelet bounds first).
void expect_same_by_source_id(const hm::Map& a, const hm::Map& b, double tol_m) {
    ASSERT_EQ(a.boundaries.size(), b.boundaries.size());
    std::map<std::string, const hm::Boundary*> by_id;
    for (const auto& x : b.boundaries) by_id[x.source_id] = &x;
    ASSERT_EQ(by_id.size(), b.boundaries.size()) << "source ids are not unique";
    for (const auto& x : a.boundaries) {
        ASSERT_EQ(by_id.count(x.source_id), 1u) << x.source_id;
        const hm::Boundary& y = *by_id[x.source_id];
        EXPECT_EQ(x.type, y.type) << x.source_id;
        EXPECT_EQ(x.road_id, y.road_id) << x.source_id;
        EXPECT_NEAR(x.confidence, y.confidence, 1e-6) << x.source_id;
        ASSERT_EQ(x.points_local.size(), y.points_local.size()) << x.source_id;
        for (std::size_t k = 0; k < x.points_local.size(); ++k)
            EXPECT_LE((x.points_local[k] - y.points_local[k]).norm(), tol_m) << x.source_id;
    }
}

}  // namespace

TEST(GeoJson, HandMapRoundTripsWithLanesAndAttributes) {
    const hm::Map map = hand_map();
    const hm::Map back = hm::from_geojson(hm::to_geojson(map), "mem.geojson");
    hdmap_test::expect_same_boundaries(map, back, 1e-3);
    ASSERT_EQ(back.lanes.size(), 2u);
    EXPECT_EQ(back.lanes[0].successors, std::vector<int>{1});
    EXPECT_EQ(back.lanes[1].left, std::vector<int>{2});
    EXPECT_EQ(back.lanes[1].road_id, "road 7");
    EXPECT_EQ(back.source_crs, "hand-made");
    ASSERT_EQ(back.lanes[1].centerline_local.size(), 2u);
    EXPECT_LE((back.lanes[1].centerline_local[1] - map.lanes[1].centerline_local[1]).norm(), 1e-3);
}

// RFC 7946: a FeatureCollection of Features; LineString geometries of >= 2 positions [lon, lat] in range;
// no "crs" member (section 4); properties an object. Ours also: type/class/color consistent with the table.
TEST(GeoJson, OutputFollowsRfc7946AndTheSchema) {
    const hm::Map map = hand_map();
    const auto doc = nlohmann::json::parse(hm::to_geojson(map));
    EXPECT_EQ(doc.at("type"), "FeatureCollection");
    EXPECT_FALSE(doc.contains("crs"));
    ASSERT_EQ(doc.at("features").size(), map.boundaries.size());
    for (std::size_t i = 0; i < map.boundaries.size(); ++i) {
        const auto& f = doc["features"][i];
        EXPECT_EQ(f.at("type"), "Feature");
        EXPECT_EQ(f.at("geometry").at("type"), "LineString");
        const auto& coords = f["geometry"]["coordinates"];
        ASSERT_GE(coords.size(), 2u);
        for (const auto& c : coords) {
            ASSERT_EQ(c.size(), 2u);
            EXPECT_NEAR(c[0].get<double>(), -122.02, 0.01);  // lon first
            EXPECT_NEAR(c[1].get<double>(), 37.415, 0.01);
        }
        const auto& p = f.at("properties");
        EXPECT_EQ(p.at("type"), hm::to_string(map.boundaries[i].type));
        const auto cls = map.boundaries[i].lane_class();
        if (cls)
            EXPECT_EQ(p.at("class"), static_cast<int>(*cls));
        else
            EXPECT_TRUE(p.at("class").is_null());
        EXPECT_NEAR(p.at("length_m").get<double>(), 100.0, 0.1);
        EXPECT_EQ(p.at("road_id"), map.boundaries[i].road_id);
        EXPECT_DOUBLE_EQ(p.at("confidence").get<double>(), map.boundaries[i].confidence);
    }
    EXPECT_EQ(doc["features"][2]["properties"]["color"], "yellow");
    EXPECT_TRUE(doc["features"][6]["properties"]["color"].is_null());
}

TEST(GeoJson, ReadsForeignFilesWithOnlyAClassAndMultiLineStrings) {
    const std::string text = R"({"type": "FeatureCollection", "features": [
      {"type": "Feature", "properties": {"class": 2},
       "geometry": {"type": "LineString", "coordinates": [[8.40, 49.0], [8.401, 49.0]]}},
      {"type": "Feature", "properties": null,
       "geometry": {"type": "MultiLineString", "coordinates": [[[8.40, 49.001], [8.401, 49.001]],
                                                              [[8.40, 49.002], [8.401, 49.002]]]}}]})";
    const hm::Map map = hm::from_geojson(text, "foreign.geojson");
    ASSERT_EQ(map.boundaries.size(), 3u);
    EXPECT_EQ(map.boundaries[0].type, BT::kYellowSolid);
    EXPECT_EQ(map.boundaries[1].type, BT::kUnknown);
    EXPECT_NEAR(map.boundaries[0].length_m(), 73.1, 0.1);  // 0.001 deg of longitude at 49 N
}

TEST(Lanelet2Writer, HandMapReadsBackWithTheSameBoundariesAndLanes) {
    const hm::Map map = hand_map();
    const std::string path = hdmap_test::temp_path("hand.osm");
    hm::write_lanelet2(map, path);
    const std::string text = hm::read_text_file(path);
    EXPECT_NE(text.find("<!-- sio-mapper lane map; projection origin lat=37.415400000000 lon=-122.016300000000"),
              std::string::npos);
    EXPECT_NE(text.find("<tag k='type' v='line_thin' />"), std::string::npos);
    EXPECT_NE(text.find("<tag k='subtype' v='dashed' />"), std::string::npos);
    EXPECT_NE(text.find("<tag k='color' v='yellow' />"), std::string::npos);
    const hm::Map back = hm::read_lanelet2(path);
    EXPECT_DOUBLE_EQ(back.crs.origin.lat_deg, 37.4154);  // the recorded origin is the frame again
    expect_same_by_source_id(map, back, 1e-3);
    ASSERT_EQ(back.lanes.size(), 2u);
    EXPECT_EQ(back.boundaries[static_cast<std::size_t>(back.lanes[1].left.at(0))].source_id, "b2");
    std::filesystem::remove(path);
}

// A point shared by boundaries is one node however many boundaries list it, ids in the order points are first seen,
// -0 and +0 the same coordinate; points a hair apart are two nodes.
TEST(Lanelet2Writer, EqualPointsAreOneNodeInFirstSeenOrder) {
    hm::Map map;
    map.crs.origin = {37.4154, -122.0163};
    const auto add = [&](std::vector<Eigen::Vector2d> pts) {
        hm::Boundary b;
        b.points_local = std::move(pts);
        b.type = BT::kWhiteSolid;
        map.boundaries.push_back(b);
    };
    add({{5.0, 1.0}, {0.0, 0.0}, {10.0, 0.0}});
    add({{-0.0, 0.0}, {0.0, 7.0}});
    add({{10.0, 0.0}, {10.0, 1e-9}});
    for (int i = 0; i < 3000; ++i) add({{i * 0.5, 100.0}, {(i + 1) * 0.5, 100.0}});  // a chain: 3001 nodes
    const std::string text = hm::to_lanelet2(map);
    std::size_t nodes = 0;
    for (std::size_t at = 0; (at = text.find("<node id=", at)) != std::string::npos; ++at) ++nodes;
    EXPECT_EQ(nodes, 3u + 1u + 1u + 3001u);
    // Way 1 (first id after the nodes) is 1 2 3; way 2 starts at node 2 (the same origin) and adds node 4.
    const auto refs = [&](std::size_t way) {
        const std::size_t at = text.find("<way id='" + std::to_string(nodes + way) + "'");
        std::vector<int> out;
        for (std::size_t k = text.find("<nd ref='", at); k < text.find("</way>", at); k = text.find("<nd ref='", k + 1))
            out.push_back(std::stoi(text.substr(k + 9)));
        return out;
    };
    EXPECT_EQ(refs(1), (std::vector<int>{1, 2, 3}));
    EXPECT_EQ(refs(2), (std::vector<int>{2, 4}));
    EXPECT_EQ(refs(3), (std::vector<int>{3, 5}));
    EXPECT_EQ(refs(5), (std::vector<int>{7, 8}));
}

TEST(Lanelet2Writer, WithoutOurTagsTypesComeFromLanelet2Tags) {
    // Strip the sio:type tags: Lanelet2's own type/subtype/color must give the same types for painted lines.
    const hm::Map map = hand_map();
    std::string text = hm::to_lanelet2(map);
    for (std::size_t at; (at = text.find("<tag k='sio:type'")) != std::string::npos;)
        text.erase(at, text.find('\n', at) - at + 1);
    const std::string path = hdmap_test::temp_path("plain.osm");
    write_file(path, text);
    const hm::Map back = hm::read_lanelet2(path);
    std::map<std::string, BT> type_of;
    for (const auto& b : back.boundaries) type_of[b.source_id] = b.type;
    EXPECT_EQ(type_of["b0"], BT::kWhiteSolid);
    EXPECT_EQ(type_of["b1"], BT::kWhiteBroken);
    EXPECT_EQ(type_of["b2"], BT::kDoubleYellow);
    EXPECT_EQ(type_of["b3"], BT::kYellowBroken);
    EXPECT_EQ(type_of["b4"], BT::kYellowSolid);
    std::filesystem::remove(path);
}

// Two pieces of a two-way road: the centre line is one way per piece, drawn eastwards, the left bound of the
// westbound lanes too. Read back, both directions continue (bounds oriented as Lanelet2 orients them), and
// sio:intersection survives.
TEST(Lanelet2Writer, CentreLineSharedByOppositeLanesKeepsBothDirectionsConnected) {
    hm::Map map;
    map.crs = host::geo::LocalFrame({49.0, 8.4}).crs();
    auto line = [&](double x0, double x1, double y, BT t) {
        hm::Boundary b;
        b.source_id = "b" + std::to_string(map.boundaries.size());
        b.type = t;
        b.points_local = {{x0, y}, {0.5 * (x0 + x1), y}, {x1, y}};
        if (t == BT::kWhiteSolid && y > 0) std::reverse(b.points_local.begin(), b.points_local.end());  // westbound
        map.boundaries.push_back(std::move(b));
        return static_cast<int>(map.boundaries.size()) - 1;
    };
    auto lane = [&](int left, int right, bool junction) {
        hm::Lane l;
        l.source_id = "l" + std::to_string(map.lanes.size());
        l.left = {left};
        l.right = {right};
        l.is_intersection = junction;
        map.lanes.push_back(std::move(l));
        return static_cast<int>(map.lanes.size()) - 1;
    };
    for (double x0 : {-50.0, 0.0}) {
        const int north = line(x0, x0 + 50, 3.3, BT::kWhiteSolid), centre = line(x0, x0 + 50, 0, BT::kDoubleYellow);
        const int south = line(x0, x0 + 50, -3.3, BT::kWhiteSolid);
        lane(centre, south, x0 == 0.0);  // eastbound (the east piece marked as a junction lanelet)
        lane(centre, north, false);      // westbound: its left bound runs against it
    }
    const std::string path = hdmap_test::temp_path("two_way.osm");
    hm::write_lanelet2(map, path);
    const hm::Map back = hm::read_lanelet2(path);
    std::filesystem::remove(path);
    ASSERT_EQ(back.lanes.size(), 4u);
    std::map<std::string, const hm::Lane*> by_id;
    for (const auto& l : back.lanes) by_id[l.source_id] = &l;
    auto succ = [&](const std::string& id) {
        std::vector<std::string> out;
        for (int s : by_id.at(id)->successors) out.push_back(back.lanes[static_cast<std::size_t>(s)].source_id);
        return out;
    };
    EXPECT_EQ(succ("l0"), std::vector<std::string>{"l2"});  // eastbound: west piece -> east piece
    EXPECT_EQ(succ("l3"), std::vector<std::string>{"l1"});  // westbound: east piece -> west piece
    EXPECT_TRUE(succ("l1").empty());
    EXPECT_TRUE(by_id.at("l2")->is_intersection);
    EXPECT_FALSE(by_id.at("l0")->is_intersection);
}

TEST(Lanelet2Writer, KarlsruheAndPittsburghRoundTrip) {
    const std::string karlsruhe = hdmaps_dir() + "/lanelet2-karlsruhe/mapping_example.osm";
    const std::string pit =
        hdmaps_dir() + "/argoverse2/log_map_archive_7fab2350-7eaf-3b7e-a39d-6937a4c1bede____PIT_city_47896.json";
    if (!std::filesystem::exists(karlsruhe) || !std::filesystem::exists(pit))
        GTEST_SKIP() << "needs ../shared/data/hdmaps (Karlsruhe, Argoverse PIT): absent";
    for (const hm::Map& map : {hm::read_lanelet2(karlsruhe), hm::read_argoverse2(pit)}) {
        const std::string path = hdmap_test::temp_path("round.osm");
        hm::write_lanelet2(map, path);
        const hm::Map back = hm::read_lanelet2(path);
        expect_same_by_source_id(map, back, 1e-3);
        ASSERT_EQ(back.lanes.size(), map.lanes.size());
        std::filesystem::remove(path);
    }
    // Karlsruhe's topology (shared end nodes) survives: the same successors.
    const hm::Map map = hm::read_lanelet2(karlsruhe);
    const std::string path = hdmap_test::temp_path("round2.osm");
    hm::write_lanelet2(map, path);
    const hm::Map back = hm::read_lanelet2(path);
    for (std::size_t i = 0; i < map.lanes.size(); ++i) {
        EXPECT_EQ(back.lanes[i].source_id, map.lanes[i].source_id);
        EXPECT_EQ(back.lanes[i].successors, map.lanes[i].successors) << map.lanes[i].source_id;
    }
    std::filesystem::remove(path);
}

TEST(BadInput, MissingFilesThrowNamingTheFile) {
    const std::string p = "/nonexistent/dir/map_PIT_.json";
    expect_error_naming(p, [&] { hm::read_argoverse2(p); });
    expect_error_naming(p, [&] { hm::read_lanelet2(p); });
    expect_error_naming(p, [&] { hm::read_apollo(p); });
    expect_error_naming(p, [&] { hm::read_opendrive(p); });
    expect_error_naming(p, [&] { hm::read_geojson(p); });
    expect_error_naming(p, [&] { hm::write_geojson(hand_map(), p); });
}

TEST(BadInput, TruncatedRealFilesThrowNamingTheFile) {
    const std::vector<std::pair<std::string, int>> files{
        {"/argoverse2/log_map_archive_dummy_log_map_v2_gs1B8ZCv7DMi8cMt5aN5rSYjQidJXvGP__MIA.json", 0},
        {"/lanelet2-karlsruhe/mapping_example.osm", 1},
        {"/apollo-borregas/base_map.txt", 2},
        {"/opendrive-munich-mona/MONAEast.xodr", 3}};
    for (const auto& [rel, kind] : files) {
        if (!std::filesystem::exists(hdmaps_dir() + rel)) GTEST_SKIP() << "needs ../shared/data/hdmaps" << rel;
        const std::string text = hm::read_text_file(hdmaps_dir() + rel);
        std::string name = "truncated__MIA";
        name.append(rel, rel.rfind('.'));
        const std::string path = hdmap_test::temp_path(name);
        write_file(path, text.substr(0, text.size() / 2));
        expect_error_naming(path, [&, kind = kind] {
            if (kind == 0) hm::read_argoverse2(path);
            if (kind == 1) hm::read_lanelet2(path);
            if (kind == 2) hm::read_apollo(path);
            if (kind == 3) hm::read_opendrive(path);
        });
        std::filesystem::remove(path);
    }
}

// Found by tests/fuzz: each was another exception, undefined behaviour or a 20 s sampling loop; now an Error
// naming the file.
TEST(BadInput, FuzzFindingsAreErrorsNamingTheFile) {
    auto expect_error = [](const std::string& path, const std::function<void()>& read, const std::string& fragment) {
        try {
            read();
            ADD_FAILURE() << "no Error for " << path;
        } catch (const hm::Error& e) {
            const std::string msg = e.what();
            EXPECT_NE(msg.find(path), std::string::npos) << msg;
            EXPECT_NE(msg.find(fragment), std::string::npos) << msg;
        }
    };
    // fuzz_lanelet2: a map centred at 89 N has no local frame (was host::geo::Error, not the reader's).
    const std::string polar = hdmap_test::temp_path("polar.osm");
    write_file(polar, R"(<osm>
  <node id='1' lat='89.0' lon='8.4'/><node id='2' lat='89.001' lon='8.4'/>
  <node id='3' lat='89.0' lon='8.401'/><node id='4' lat='89.001' lon='8.401'/>
  <way id='10'><nd ref='1'/><nd ref='2'/><tag k='type' v='line_thin'/><tag k='subtype' v='solid'/></way>
  <way id='11'><nd ref='3'/><nd ref='4'/><tag k='type' v='line_thin'/><tag k='subtype' v='solid'/></way>
  <relation id='20'><member type='way' ref='10' role='left'/><member type='way' ref='11' role='right'/>
    <tag k='type' v='lanelet'/></relation>
</osm>)");
    expect_error(
        polar, [&] { (void)hm::read_lanelet2(polar); }, "no local frame");
    // fuzz_apollo: a UTM zone of 1.7e83 (its cast to int was undefined behaviour).
    const std::string apollo = hdmap_test::temp_path("zone.txt");
    write_file(apollo, "header { projection { proj: \"+proj=utm +zone=1.7e83\" } }\nlane { id { id: \"a\" } }\n");
    expect_error(
        apollo, [&] { (void)hm::read_apollo(apollo); }, "zone");
    // fuzz_opendrive: a road 1333 km long (2.7 million samples per border at 0.5 m) and a section far beyond it.
    const std::string xodr = hdmap_test::temp_path("long.xodr");
    const std::string road = R"(<?xml version="1.0"?>
<OpenDRIVE><header><geoReference><![CDATA[+proj=tmerc +lat_0=48 +lon_0=11 +k=1 +x_0=0 +y_0=0]]></geoReference></header>
 <road id="A" length="LENGTH" junction="-1">
  <planView><geometry s="0" x="0" y="0" hdg="0" length="100"><line/></geometry></planView>
  <lanes><laneSection s="S"><right><lane id="-1" type="driving"><width sOffset="0" a="3.5" b="0" c="0" d="0"/></lane></right>
   <center><lane id="0" type="none"/></center></laneSection></lanes>
 </road>
</OpenDRIVE>)";
    auto with = [&](const std::string& length, const std::string& s) {
        std::string text = road;
        text.replace(text.find("LENGTH"), 6, length);
        text.replace(text.find("\"S\""), 3, "\"" + s + "\"");
        write_file(xodr, text);
    };
    with("1333300", "0");
    expect_error(
        xodr, [&] { (void)hm::read_opendrive(xodr); }, "has length 1.3333e+06 m");
    with("100", "1e300");
    expect_error(
        xodr, [&] { (void)hm::read_opendrive(xodr); }, "laneSection at s = 1e+300 m");
    with("100", "0");
    EXPECT_NO_THROW((void)hm::read_opendrive(xodr));
    // A lane on the wrong side for its id was looked up past its side's end (ASan), and an id beyond int.
    std::string wrong_side = road;
    wrong_side.replace(wrong_side.find("LENGTH"), 6, "100");
    wrong_side.replace(wrong_side.find("\"S\""), 3, "\"0\"");
    const std::string good_lane = "<lane id=\"-1\"";
    for (const std::string& bad : {std::string("<lane id=\"1\""), std::string("<lane id=\"-1e300\"")}) {
        std::string text = wrong_side;
        text.replace(text.find(good_lane), good_lane.size(), bad);
        write_file(xodr, text);
        expect_error(
            xodr, [&] { (void)hm::read_opendrive(xodr); }, "lane id");
    }
    // fuzz_aerial_lanes: a node 70,000 px outside a 5 m/px image (one 350 km edge: 45 s of sampling), a tile 21 km
    // a side, and a lane graph of thousands of km inside it.
    const std::string lanes = hdmap_test::temp_path("sat_0_lanes.json");
    const auto aerial = [](const std::string& m_per_px, const std::string& nodes, const std::string& edges) {
        return R"({"meters_per_pixel": )" + m_per_px + R"(, "image_size_px": [4096, 4096], "corner_lat_lon": [1, 2],
            "lane_graph": {"nodes_px": )" +
               nodes + R"(, "directed_edges": )" + edges + "}}";
    };
    write_file(lanes, aerial("0.125", "[[2048, 2048], [71017, 2048]]", R"([[0, 1, "way"]])"));
    expect_error(
        lanes, [&] { (void)hm::read_aerial_lanes(lanes); }, "lies far outside");
    write_file(lanes, aerial("5.125", "[[2048, 2048], [4000, 2048]]", R"([[0, 1, "way"]])"));
    expect_error(
        lanes, [&] { (void)hm::read_aerial_lanes(lanes); }, "more than 20 km");
    std::string many = "[";
    for (int k = 0; k < 200; ++k) many += std::string(k ? ", " : "") + R"([0, 1, "way"])";
    write_file(lanes, aerial("4.0", "[[-3000, -3000], [7000, 7000]]", many + "]"));
    expect_error(
        lanes, [&] { (void)hm::read_aerial_lanes(lanes); }, "more than 2,000 km");
    for (const std::string& p : {polar, apollo, xodr, lanes}) std::filesystem::remove(p);
}

TEST(BadInput, MalformedContentThrowsInStrictModeAndIsCollectedInLenientMode) {
    const std::string path = hdmap_test::temp_path("broken.osm");
    write_file(path, R"(<osm>
  <node id='1' lat='49.0' lon='8.4'/>
  <node id='2' lat='49.001' lon='8.4'/>
  <node id='3' lat='north' lon='8.4'/>
  <way id='10'><nd ref='1'/><nd ref='2'/><tag k='type' v='line_thin'/><tag k='subtype' v='solid'/></way>
  <way id='11'><nd ref='1'/><nd ref='3'/><tag k='type' v='line_thin'/><tag k='subtype' v='dashed'/></way>
  <relation id='20'><member type='way' ref='10' role='left'/><member type='way' ref='99' role='right'/>
    <tag k='type' v='lanelet'/></relation>
</osm>)");
    expect_error_naming(path, [&] { hm::read_lanelet2(path); });
    hm::ReadOptions lenient;
    lenient.lenient = true;
    const hm::Map map = hm::read_lanelet2(path, lenient);
    EXPECT_EQ(map.boundaries.size(), 1u);  // way 11 keeps one valid node only: dropped
    EXPECT_EQ(map.lanes.size(), 1u);
    EXPECT_GE(map.problems.size(), 3u);  // bad node, missing way, lanelet side, short way
    for (const auto& p : map.problems) EXPECT_EQ(p.rfind(path + ": ", 0), 0u) << p;
    std::filesystem::remove(path);

    const std::string json = hdmap_test::temp_path("bad__PIT.json");
    write_file(json, R"({"lane_segments": {"1": {"id": 1, "left_lane_boundary": [{"x": 1}]}}})");
    expect_error_naming(json, [&] { hm::read_argoverse2(json); });
    write_file(json, "{\"lane_segments\": [1, 2");
    expect_error_naming(json, [&] { hm::read_argoverse2(json); });
    expect_error_naming(json, [&] { hm::read_geojson(json); });
    write_file(json, R"({"type": "Feature"})");
    expect_error_naming(json, [&] { hm::read_geojson(json); });
    std::filesystem::remove(json);

    const std::string xodr = hdmap_test::temp_path("bad.xodr");
    write_file(xodr, "<OpenDRIVE><road id='1' length='x'/></OpenDRIVE>");
    expect_error_naming(xodr, [&] { hm::read_opendrive(xodr); });
    write_file(xodr, "<osm/>");
    expect_error_naming(xodr, [&] { hm::read_opendrive(xodr); });
    std::filesystem::remove(xodr);

    const std::string pb = hdmap_test::temp_path("bad_base_map.txt");
    write_file(pb, "header { projection { proj: \"+proj=merc\" } }\nlane { id { id: \"a\" } }\n");
    expect_error_naming(pb, [&] { hm::read_apollo(pb); });
    std::filesystem::remove(pb);
}

TEST(Exports, RefuseBoundariesWithFewerThanTwoPoints) {
    hm::Map map = hand_map();
    map.boundaries[3].points_local.resize(1);
    EXPECT_THROW(hm::to_geojson(map), hm::Error);
    EXPECT_THROW(hm::to_lanelet2(map), hm::Error);
    std::ostringstream geojson, osm;  // the streamed writers refuse before writing a byte: no half file
    EXPECT_THROW(hm::write_geojson(map, geojson), hm::Error);
    EXPECT_THROW(hm::write_lanelet2(map, osm), hm::Error);
    EXPECT_TRUE(geojson.str().empty());
    EXPECT_TRUE(osm.str().empty());
}

// The path writers replace a file whole: one opened before the write still reads the old map to its end (the new
// text went to a temporary renamed over it, not into the old file), a new open reads the new map, and nothing
// else is left in the folder.
TEST(Exports, PathWritersReplaceTheFileWholeAndLeaveNoTemporary) {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / "sio_hdmap_replace_test";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    const std::string path = (dir / "map.geojson").string();
    hm::Map map = hand_map();
    hm::write_geojson(map, path);
    const std::string old_text = hm::to_geojson(map);
    std::ifstream held(path, std::ios::binary);
    map.lanes.clear();
    hm::write_geojson(map, path);
    std::ostringstream still;
    still << held.rdbuf();
    EXPECT_EQ(still.str(), old_text);
    EXPECT_EQ(hm::read_text_file(path), hm::to_geojson(map));
    const std::string osm = (dir / "map.osm").string();
    hm::write_lanelet2(map, osm);
    EXPECT_EQ(hm::read_text_file(osm), hm::to_lanelet2(map));
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()), 2);
    std::filesystem::remove_all(dir);
}

// The streamed writers put out exactly the canonical text of their own document: what nlohmann::json writes for
// the parsed file (sorted keys, its number formatting, indent 1) is the file, byte for byte.
TEST(GeoJson, StreamedTextIsTheDumpOfItsOwnDocument) {
    hm::Map map = hand_map();
    const std::string text = hm::to_geojson(map);
    EXPECT_EQ(nlohmann::json::parse(text).dump(1), text);
    std::ostringstream streamed;
    hm::write_geojson(map, streamed);
    EXPECT_EQ(streamed.str(), text);
    map.lanes.clear();  // empty arrays are "[]", as nlohmann writes them
    const std::string no_lanes = hm::to_geojson(map);
    EXPECT_NE(no_lanes.find("\"sio:lanes\": []"), std::string::npos);
    EXPECT_EQ(nlohmann::json::parse(no_lanes).dump(1), no_lanes);
    map.boundaries.clear();
    const std::string empty = hm::to_geojson(map);
    EXPECT_EQ(nlohmann::json::parse(empty).dump(1), empty);
}

// JsonWriter against nlohmann's own dump of the same document, compact and indented, with nesting and empty
// containers.
TEST(JsonWriter, WritesWhatDumpWritesForTheWholeDocument) {
    const nlohmann::json inner = {{"a", {1, 2.5, "x\ny"}}, {"b", nlohmann::json::object()}, {"c", nullptr}};
    const nlohmann::json doc = {{"empty", nlohmann::json::array()},
                                {"items", {inner, 3, nlohmann::json::array({nlohmann::json::array()})}},
                                {"z", "end"}};
    for (const int indent : {-1, 0, 1, 2, 4}) {
        std::ostringstream out;
        hm::JsonWriter w(out, indent, 0, true);
        w.key("empty");
        w.open_child(false).close();
        w.key("items");
        hm::JsonWriter items = w.open_child(false);
        items.item();
        items.value(inner);
        items.item();
        items.value(3);
        items.item();
        hm::JsonWriter nested = items.open_child(false);
        nested.item();
        nested.value(nlohmann::json::array());
        nested.close();
        items.close();
        w.key("z");
        w.value("end");
        w.close();
        EXPECT_EQ(out.str(), doc.dump(indent)) << "indent " << indent;
    }
}
