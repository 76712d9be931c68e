// The Lanelet2 export of built lanelets read back by read_lanelet2: the same lanelets and successors (these come
// from shared end nodes only), a routing check that fails once one shared node is broken, the line tags that
// decide lane changes, and the lane-graph GeoJSON.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>
#include <nlohmann/json.hpp>

#include "host/hdmap/io.h"
#include "host/lanelet/lanelet.h"
#include "lanelet_fixtures.h"

namespace {

using namespace lanelet_test;
using host::hdmap::Map;
using host::lanelet::LaneletRoad;
using host::osm::Oneway;

// A T junction: a 2 + 2 main road west-east through node 2, a 1 + 1 side road south; painted, lines stopping
// 12 m short of the junction; no U-turns at the far ends.
Map built_t_junction() {
    Map m = empty_map();
    auto paint = [&](Eigen::Vector2d a, Eigen::Vector2d b, int n, double ta, double tb) {
        const Eigen::Vector2d u = (b - a).normalized(), nl(-u.y(), u.x());
        a += ta * u, b -= tb * u;
        for (int k = -n; k <= n; ++k)
            add_line(m, straight(a + 3.3 * k * nl, b + 3.3 * k * nl, 2.0),
                     k == 0             ? BoundaryType::kDoubleYellow
                     : std::abs(k) == n ? BoundaryType::kWhiteSolid
                                        : BoundaryType::kWhiteBroken);
    };
    paint({-150, 0}, {0, 0}, 2, 0, 12);
    paint({0, 0}, {150, 0}, 2, 12, 0);
    paint({0, 0}, {0, -150}, 1, 12, 0);
    LaneletRoad main = road(10, {{-150, 0}, {0, 0}, {150, 0}}, {1, 2, 3}, Oneway::kNo, 4, 13.2);
    main.lanes_forward = main.lanes_backward = 2;
    LaneletRoad side = road(11, {{0, 0}, {0, -150}}, {2, 4}, Oneway::kNo, 2, 6.6);
    side.lanes_forward = side.lanes_backward = 1;
    const std::vector<LaneletRoad> roads{main, side};
    host::lanelet::LaneletConfig cfg;
    cfg.dead_end_u_turns = false;
    host::lanelet::build_lanelets(m, roads, cfg);
    return m;
}

Map round_trip(const Map& m, const std::string& name) {
    const std::string path = (std::filesystem::temp_directory_path() / ("sio_lanelet_" + name + ".osm")).string();
    host::hdmap::write_lanelet2(m, path);
    Map back = host::hdmap::read_lanelet2(path);
    std::filesystem::remove(path);
    return back;
}

// Lane index by source id.
std::map<std::string, int> by_id(const Map& m) {
    std::map<std::string, int> out;
    for (std::size_t l = 0; l < m.lanes.size(); ++l) out[m.lanes[l].source_id] = static_cast<int>(l);
    return out;
}

int road_lane_near(const Map& m, const Eigen::Vector2d& p) {
    int best = -1;
    double best_d = 1e300;
    for (std::size_t l = 0; l < m.lanes.size(); ++l) {
        if (m.lanes[l].is_intersection) continue;
        for (const auto& q : host::lanelet::lane_centerline(m, m.lanes[l]))
            if ((q - p).norm() < best_d) best_d = (q - p).norm(), best = static_cast<int>(l);
    }
    return best;
}

TEST(LaneletExport, ReadBackGivesTheSameLaneletsAndSuccessors) {
    const Map m = built_t_junction();
    const Map back = round_trip(m, "t");
    ASSERT_EQ(back.lanes.size(), m.lanes.size());
    const auto ids = by_id(back);
    int junction = 0;
    for (const auto& lane : m.lanes) {
        ASSERT_EQ(ids.count(lane.source_id), 1u) << lane.source_id;
        const auto& b = back.lanes[static_cast<std::size_t>(ids.at(lane.source_id))];
        std::set<std::string> want, got;
        for (int s : lane.successors) want.insert(m.lanes[static_cast<std::size_t>(s)].source_id);
        for (int s : b.successors) got.insert(back.lanes[static_cast<std::size_t>(s)].source_id);
        EXPECT_EQ(got, want) << lane.source_id;
        EXPECT_EQ(b.is_intersection, lane.is_intersection) << lane.source_id;
        junction += lane.is_intersection;
        // The same direction of travel, from the sides alone (as Lanelet2 orients them).
        const auto c0 = host::lanelet::lane_centerline(m, lane);
        const auto c1 = host::lanelet::lane_centerline(back, b);
        EXPECT_LT((c0.front() - c1.front()).norm(), 0.05) << lane.source_id;
        EXPECT_LT((c0.back() - c1.back()).norm(), 0.05) << lane.source_id;
    }
    EXPECT_GT(junction, 0);
}

TEST(LaneletExport, BreakingOneSharedNodeBreaksTheRoute) {
    Map m = built_t_junction();
    const int from = road_lane_near(m, {-30, -1.65});  // eastbound inner lane, west arm
    const int to = road_lane_near(m, {30, -1.65});     // eastbound inner lane, east arm
    ASSERT_GE(from, 0);
    ASSERT_GE(to, 0);
    const std::string from_id = m.lanes[static_cast<std::size_t>(from)].source_id,
                      to_id = m.lanes[static_cast<std::size_t>(to)].source_id;
    auto routes = [&](const Map& x) -> bool {
        const auto ids = by_id(x);
        return host::lanelet::reachable(x, ids.at(from_id))[static_cast<std::size_t>(ids.at(to_id))];
    };
    ASSERT_TRUE(routes(round_trip(m, "ok")));
    // The only way on: the through junction lanelet. Move its left side's first point by a millimetre: the
    // export then writes a node of its own there, and nothing in the file says the lanelets meet.
    int through = -1;
    for (int j : m.lanes[static_cast<std::size_t>(from)].successors)
        for (int s : m.lanes[static_cast<std::size_t>(j)].successors)
            if (s == to) through = j;
    ASSERT_GE(through, 0);
    auto& left =
        m.boundaries[static_cast<std::size_t>(m.lanes[static_cast<std::size_t>(through)].left.at(0))].points_local;
    left.front().x() += 1e-3;
    EXPECT_FALSE(routes(round_trip(m, "broken")));
}

TEST(LaneletExport, LaneChangesFollowTheLineTags) {
    const Map m = built_t_junction();
    const std::string xml = host::hdmap::to_lanelet2(m);
    // Lanelet2's traffic rules allow a lane change across line_thin dashed, not across solid or virtual lines.
    EXPECT_NE(xml.find("<tag k='subtype' v='dashed' />"), std::string::npos);
    EXPECT_NE(xml.find("<tag k='subtype' v='solid_solid' />"), std::string::npos);
    EXPECT_NE(xml.find("<tag k='type' v='virtual' />"), std::string::npos);
    EXPECT_NE(xml.find("<tag k='sio:intersection' v='yes' />"), std::string::npos);
    const auto g = nlohmann::json::parse(host::lanelet::lane_graph_geojson(m));
    const int outer = road_lane_near(m, {-30, -4.95}), inner = road_lane_near(m, {-30, -1.65});
    const auto& fo = g["features"][static_cast<std::size_t>(outer)]["properties"];
    const auto& fi = g["features"][static_cast<std::size_t>(inner)]["properties"];
    EXPECT_TRUE(fo["lane_change_left"].get<bool>());    // the broken line between the two eastbound lanes
    EXPECT_FALSE(fo["lane_change_right"].get<bool>());  // the solid edge
    EXPECT_FALSE(fi["lane_change_left"].get<bool>());   // the double yellow centre line
    EXPECT_TRUE(fi["lane_change_right"].get<bool>());
}

TEST(LaneletExport, LaneGraphGeoJsonIsTheCompactDumpOfItsOwnDocument) {
    const Map m = built_t_junction();
    const std::string text = host::lanelet::lane_graph_geojson(m);
    EXPECT_EQ(nlohmann::json::parse(text).dump(), text);  // the streamed writer: nlohmann's bytes
    EXPECT_EQ(host::lanelet::lane_graph_geojson(Map{}),
              nlohmann::json::parse(host::lanelet::lane_graph_geojson(Map{})).dump());
}

TEST(LaneletExport, LaneGraphGeoJsonListsCentreLinesWithSuccessors) {
    const Map m = built_t_junction();
    const auto g = nlohmann::json::parse(host::lanelet::lane_graph_geojson(m));
    EXPECT_EQ(g["type"], "FeatureCollection");
    ASSERT_EQ(g["features"].size(), m.lanes.size());
    for (std::size_t l = 0; l < m.lanes.size(); ++l) {
        const auto& f = g["features"][l];
        EXPECT_EQ(f["geometry"]["type"], "LineString");
        EXPECT_EQ(f["properties"]["id"].get<std::size_t>(), l);
        EXPECT_EQ(f["properties"]["successors"].get<std::vector<int>>(), m.lanes[l].successors);
        for (int s : m.lanes[l].successors) {
            const auto preds =
                g["features"][static_cast<std::size_t>(s)]["properties"]["predecessors"].get<std::vector<int>>();
            EXPECT_NE(std::find(preds.begin(), preds.end(), static_cast<int>(l)), preds.end());
        }
        for (const auto& p : f["geometry"]["coordinates"]) {
            EXPECT_NEAR(p[0].get<double>(), 8.4, 0.01);  // lon, lat of the map's frame (Karlsruhe)
            EXPECT_NEAR(p[1].get<double>(), 49.0, 0.01);
        }
    }
}

}  // namespace
