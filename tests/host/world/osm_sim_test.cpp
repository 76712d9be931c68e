// Simulated OSM: error magnitudes, parsing by host/osm, closeness to the HD map, roads from lane graphs.
#include <gtest/gtest.h>

#include <filesystem>

#include "host/hdmap/aerial_lanes.h"
#include "host/osm/osm.h"
#include "host/world/lane_roads.h"
#include "host/world/osm_offsets.h"
#include "host/world/osm_sim.h"
#include "host/world/scene.h"
#include "world_fixtures.h"

namespace {

using namespace host::world;

TEST(OsmSim, ErrorMagnitudesStayInTheirRanges) {
    const Town& town = world_test::small_town();
    for (auto [lo, hi] : {std::pair{0.5, 3.0}, std::pair{1.0, 1.5}}) {
        OsmErrorConfig cfg;
        cfg.offset_min_m = lo, cfg.offset_max_m = hi;
        const SimulatedOsm osm = simulate_osm(town.roads, town.junctions, cfg);
        ASSERT_FALSE(osm.ways.empty());
        for (const OsmWay& w : osm.ways) {
            const Polyline& truth = town.roads[static_cast<std::size_t>(w.source_road)].centre_local;
            for (std::size_t k = 0; k < w.node_ids.size(); ++k) {
                const OsmNode& n = osm.node(w.node_ids[k]);
                EXPECT_GE(n.error_m, lo - 1e-9);
                EXPECT_LE(n.error_m, hi + 1e-9);
                // A junction node is displaced from the junction point, which on a roundabout lies on the circle,
                // up to a chord's sagitta (~2 cm) outside the ring's polyline.
                EXPECT_LE(distance_to(truth, n.p_local), hi + 0.05);
                if (k > 0) {  // simplified segments stay within offset + tolerance of the truth
                    const Eigen::Vector2d mid = 0.5 * (n.p_local + osm.node(w.node_ids[k - 1]).p_local);
                    EXPECT_LE(distance_to(truth, mid), hi + cfg.simplify_max_m + 0.05);
                    EXPECT_LE((n.p_local - osm.node(w.node_ids[k - 1]).p_local).norm(), cfg.max_node_spacing_m + 1.0);
                }
            }
        }
    }
    // With the measured defaults the typical node error is well under a metre, some are several metres off
    // (osm_offsets_test.cpp checks the distribution itself).
    const SimulatedOsm osm = simulate_osm(town.roads, town.junctions, {});
    std::vector<double> errors;
    for (const OsmNode& n : osm.nodes) errors.push_back(n.error_m);
    EXPECT_GT(quantile(errors, 0.5), 0.2);
    EXPECT_LT(quantile(errors, 0.5), 1.5);
    EXPECT_GT(quantile(errors, 0.95), 2.0);
    EXPECT_LE(quantile(errors, 1.0), OsmErrorConfig{}.offset_max_m + 1e-9);
    EXPECT_THROW(simulate_osm(town.roads, town.junctions, {.offset_min_m = 2, .offset_max_m = 1}), Error);
}

TEST(OsmSim, XmlParsesWithHostOsmAndLiesNearTheLaneCentres) {
    const Town& town = world_test::small_town();
    const SimulatedOsm osm = simulate_osm(town.roads, town.junctions, {});
    const std::string path = (std::filesystem::temp_directory_path() / "sio_world_osm_test.osm").string();
    const host::geo::LocalFrame frame = town.map.frame();
    write_osm_xml(
        osm, [&](const Eigen::Vector2d& p) { return frame.to_wgs84(p); }, "test -- simulated", path);
    const host::osm::RoadSet set = host::osm::read_roads(path);
    ASSERT_EQ(set.roads.size(), osm.ways.size());
    const auto centres = lane_centrelines(town.map);
    int near_3m = 0, nodes = 0;
    for (std::size_t i = 0; i < set.roads.size(); ++i) {
        const host::osm::Road& r = set.roads[i];
        const CentrelineRoad& truth = town.roads[static_cast<std::size_t>(osm.ways[i].source_road)];
        EXPECT_EQ(r.lanes.value_or(-1), truth.lanes());
        EXPECT_EQ(r.oneway != host::osm::Oneway::kNo, truth.oneway || truth.roundabout);
        for (const auto& ll : r.geometry) {
            const Eigen::Vector2d p = frame.to_local(ll);
            // The cap, plus a roundabout junction's sagitta (above).
            EXPECT_LE(distance_to(truth.centre_local, p), OsmErrorConfig{}.offset_max_m + 0.05)
                << "within the error's cap of the road's true centre";
            double best = 1e9;
            for (const auto& c : centres) best = std::min(best, distance_to(c, p));
            // The road centre is up to half a lane (1.8 m) from the nearest lane centre (a two-way road's centre
            // line), plus the curvature of junction lanes near shared nodes.
            EXPECT_LE(best, OsmErrorConfig{}.offset_max_m + 1.8 + 0.5);
            near_3m += best <= 3.0;
            ++nodes;
        }
    }
    EXPECT_GT(near_3m, 0.8 * nodes);
    // Shared junction nodes keep the network connected.
    const host::osm::RoadGraph g = host::osm::build_road_graph(set.roads);
    int junctions = 0;
    for (const auto& v : g.vertices) junctions += v.degree >= 3;
    EXPECT_GT(junctions, 3);
    std::filesystem::remove(path);
}

// A hand-made lane graph: a two-way road of 2 + 2 lanes (3.5 m apart), and a one-way road of 3 lanes.
host::hdmap::LaneGraph parallel_lanes(const std::vector<std::pair<double, bool>>& lanes, double y0) {
    host::hdmap::LaneGraph g;
    for (auto [off, forward] : lanes) {
        const int base = static_cast<int>(g.nodes_m.size());
        for (int k = 0; k <= 10; ++k) g.nodes_m.emplace_back(forward ? 10.0 * k : 100.0 - 10.0 * k, y0 + off);
        for (int k = 0; k < 10; ++k) g.edges.push_back({base + k, base + k + 1, false});
    }
    return g;
}

TEST(LaneRoads, TwoWayAndOneWayRoadsFromLaneGraphs) {
    {
        const auto g = parallel_lanes({{-5.25, true}, {-1.75, true}, {1.75, false}, {5.25, false}}, 0);
        const auto roads = roads_from_lane_graph(g);
        ASSERT_EQ(roads.size(), 1u);
        EXPECT_EQ(roads[0].lanes_forward, 2);
        EXPECT_EQ(roads[0].lanes_backward, 2);
        EXPECT_FALSE(roads[0].oneway);
        for (const auto& p : roads[0].centre_local) EXPECT_NEAR(p.y(), 0.0, 1e-6);
        EXPECT_NEAR(length_m(roads[0].centre_local), 100.0 + 2 * 8.0, 1.0);
    }
    {
        const auto g = parallel_lanes({{0, true}, {3.5, true}, {7.0, true}}, 50);
        const auto roads = roads_from_lane_graph(g);
        ASSERT_EQ(roads.size(), 1u);
        EXPECT_EQ(roads[0].lanes(), 3);
        EXPECT_TRUE(roads[0].oneway);
        for (const auto& p : roads[0].centre_local) EXPECT_NEAR(p.y(), 53.5, 1e-6);
    }
}

// A crossroads of two two-way roads (one lane each way, 3.5 m apart) whose lanes stop 12 to 20 m from the centre
// (east, north, west, south), with link lanes inside the intersection; the arms run out to 72 m, where the tile
// ends.
host::hdmap::LaneGraph crossroads() {
    host::hdmap::LaneGraph g;
    const auto chain = [&](Eigen::Vector2d a, Eigen::Vector2d b, bool link) {
        const int base = static_cast<int>(g.nodes_m.size()), n = static_cast<int>(std::ceil((b - a).norm() / 4));
        for (int k = 0; k <= n; ++k) g.nodes_m.push_back(a + (b - a) * k / n);
        for (int k = 0; k < n; ++k) g.edges.push_back({base + k, base + k + 1, link});
    };
    const double stop[4] = {12, 20, 16, 12};
    for (int arm = 0; arm < 4; ++arm) {
        const double h = arm * M_PI / 2, s = stop[arm], t = stop[(arm + 2) % 4];
        const Eigen::Vector2d u(std::cos(h), std::sin(h)), n(-u.y(), u.x());
        chain(72 * u - 1.75 * n, s * u - 1.75 * n, false);  // inbound, on the right of the way in
        chain(s * u + 1.75 * n, 72 * u + 1.75 * n, false);  // outbound
        const Eigen::Vector2d v(-u.x(), -u.y()), m(-v.y(), v.x());
        chain(s * u - 1.75 * n, t * v + 1.75 * m, true);  // straight on, through the intersection
    }
    return g;
}

TEST(LaneRoads, DerivedRoadsMeetAtJunctionsAsOsmWays) {
    const DerivedRoads net = derive_road_network(crossroads(), {});
    ASSERT_EQ(net.roads.size(), 4u);
    ASSERT_EQ(net.junctions.size(), 1u);
    // Straight roads meet where they cross: the centre, not a bend towards the ends' centroid (-1, 2).
    EXPECT_LT(net.junctions[0].norm(), 0.01);
    for (const CentrelineRoad& r : net.roads) {
        EXPECT_EQ(r.lanes(), 2);
        const bool starts_inside = r.from_junction == 0;
        EXPECT_NE(starts_inside, r.to_junction == 0) << "one end at the junction, the other free";
        const Eigen::Vector2d inner = starts_inside ? r.centre_local.front() : r.centre_local.back();
        const Eigen::Vector2d outer = starts_inside ? r.centre_local.back() : r.centre_local.front();
        EXPECT_LT(inner.norm(), 0.01);
        // The free end stays where the lanes end at the tile's edge (no link there), within the reach on.
        EXPECT_NEAR(outer.norm(), 72, LaneRoadsConfig{}.extend_ends_m + 0.5);
        EXPECT_LT(distance_to(r.centre_local, 0.5 * (inner + outer)), 0.01) << "no bend: the way runs straight";
    }
    // The simulated OSM shares the junction node, so host/osm sees one vertex of degree 4.
    const SimulatedOsm osm = simulate_osm(net.roads, net.junctions, {});
    int shared = 0;
    for (const OsmWay& w : osm.ways) shared += (w.node_ids.front() == 1) + (w.node_ids.back() == 1);
    EXPECT_EQ(shared, 4);
    // Without its links the same lanes are four roads that stop short: no junction.
    host::hdmap::LaneGraph no_links = crossroads();
    std::erase_if(no_links.edges, [](const auto& e) { return e.is_link; });
    EXPECT_TRUE(derive_road_network(no_links, {}).junctions.empty());
}

TEST(LaneRoads, PiecesOfOneRoadMeetWhereTheLaneCountChanges) {
    // Two lanes one way for 50 m, then a third lane opens on the left for 50 m: two roads that continue each other.
    host::hdmap::LaneGraph g = parallel_lanes({{0, true}, {3.5, true}}, 0);
    const int base = static_cast<int>(g.nodes_m.size());
    for (int k = 0; k <= 5; ++k) g.nodes_m.emplace_back(50.0 + 10.0 * k, 7.0);
    for (int k = 0; k < 5; ++k) g.edges.push_back({base + k, base + k + 1, false});
    const DerivedRoads net = derive_road_network(g, {});
    ASSERT_EQ(net.roads.size(), 2u);
    ASSERT_EQ(net.junctions.size(), 1u);
    EXPECT_EQ(net.roads[0].lanes() + net.roads[1].lanes(), 5);
    EXPECT_EQ((net.roads[0].to_junction == 0) + (net.roads[0].from_junction == 0) + (net.roads[1].to_junction == 0) +
                  (net.roads[1].from_junction == 0),
              2);
    EXPECT_NEAR(net.junctions[0].x(), 50.0, 3.0);
}

TEST(LaneRoads, PaintedLinesThatBoundNoLaneGiveARoad) {
    // One lane between two solid lines, plus three lines of a junction drawn without lanes (Lanelet2 style):
    // two painted lines 3.5 m apart and a kerb beside them.
    host::hdmap::Map map;
    const auto line = [&](double y, host::hdmap::BoundaryType t, double x0, double x1) {
        host::hdmap::Boundary b;
        b.type = t;
        for (double x = x0; x <= x1 + 1e-9; x += 5) b.points_local.emplace_back(x, y);
        map.boundaries.push_back(b);
        return static_cast<int>(map.boundaries.size()) - 1;
    };
    using BT = host::hdmap::BoundaryType;
    host::hdmap::Lane lane;
    lane.left = {line(1.75, BT::kWhiteSolid, 0, 100)};
    lane.right = {line(-1.75, BT::kWhiteSolid, 0, 100)};
    map.lanes.push_back(lane);
    line(200, BT::kWhiteBroken, 0, 60);
    line(203.5, BT::kWhiteBroken, 0, 60);
    line(207, BT::kCurb, 0, 60);
    const host::hdmap::LaneGraph g = lone_line_graph(map);
    ASSERT_EQ(g.nodes_m.size(), 26u);  // the two painted junction lines, 13 points each; not the lane's, not the kerb
    for (const auto& p : g.nodes_m) EXPECT_TRUE(p.y() == 200 || p.y() == 203.5) << p.transpose();
    EXPECT_EQ(g.edges.size(), 24u);
    const auto roads = roads_from_lane_graph(g);
    ASSERT_EQ(roads.size(), 1u);  // one road between the two lines, as OSM would map it
    EXPECT_EQ(roads[0].lanes(), 2);
    for (const auto& p : roads[0].centre_local) EXPECT_NEAR(p.y(), 201.75, 1e-6);
}

TEST(LaneRoads, TownLaneGraphGivesRoadsNearTheTruth) {
    const Town& town = world_test::small_town();
    const auto roads = roads_from_lane_graph(lane_graph_of(town.map));
    ASSERT_GT(roads.size(), 5u);
    double derived = 0;
    for (const auto& r : roads) {
        derived += length_m(r.centre_local);
        // Sample points (away from the extended ends) lie on some true road centre line; where a lane is added
        // on one side (the taper), the carriageway's middle moves half a lane off the painted centre.
        const Eigen::Vector2d p = r.centre_local[r.centre_local.size() / 2];
        double best = 1e9;
        for (const auto& t : town.roads) best = std::min(best, distance_to(t.centre_local, p));
        EXPECT_LT(best, 2.0) << "derived road " << &r - roads.data();
    }
    EXPECT_GT(derived, 0.7 * town.road_length_m());
}

}  // namespace

namespace {

TEST(LaneRoads, OsmPriorForARealAerialLanesTile) {
    const std::string path = std::string(SIO_SHARED_DIR) + "/data/aerial-lanes/sat_1_lanes.json";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "needs ../shared/data/aerial-lanes/sat_1_lanes.json: absent";
    const host::hdmap::AerialLanesTile tile = host::hdmap::read_aerial_lanes(path);
    const auto roads = roads_from_lane_graph(tile.graph);
    ASSERT_GT(roads.size(), 10u);
    const SimulatedOsm osm = simulate_osm(roads, {}, {});
    const host::geo::LocalFrame frame(tile.centre_wgs84());
    const std::string out = (std::filesystem::temp_directory_path() / "sio_world_prior_test.osm").string();
    write_osm_xml(
        osm, [&](const Eigen::Vector2d& p) { return frame.to_wgs84(p); }, "simulated", out);
    const host::osm::RoadSet set = host::osm::read_roads(out);
    EXPECT_EQ(set.roads.size(), osm.ways.size());
    // Every simulated node lies near the lane graph: within the OSM error plus half a carriageway.
    std::vector<Polyline> ways;
    for (const auto& e : tile.graph.edges)
        if (!e.is_link)
            ways.push_back({tile.graph.nodes_m[static_cast<std::size_t>(e.from)],
                            tile.graph.nodes_m[static_cast<std::size_t>(e.to)]});
    for (const OsmNode& n : osm.nodes) {
        double best = 1e9;
        for (const auto& w : ways) best = std::min(best, distance_to(w, n.p_local));
        EXPECT_LT(best, OsmErrorConfig{}.offset_max_m + 8.0 + 5.5) << "node " << n.id;
    }
    std::filesystem::remove(out);
}

}  // namespace
