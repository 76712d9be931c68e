// Lanelets rebuilt from a procedural town's painted lines and its roads, scored against the town's true lanes
// (host/world: lanes with centre lines and successors, junction lanes included). Figures in
// docs/design/lanelet.md "Measured".
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "host/hdmap/io.h"
#include "host/lanelet/lanelet.h"
#include "host/lanelet/score.h"
#include "host/osm/osm.h"
#include "host/tiling/road_network.h"
#include "host/world/osm_sim.h"
#include "host/world/town.h"

namespace {

using host::hdmap::Map;
using host::lanelet::LaneletRoad;

// The painted lines of a true map: what the mapper sees (curbs and virtual lines are not paint).
Map painted_lines(const Map& truth) {
    Map m;
    m.crs = truth.crs;
    for (const auto& b : truth.boundaries)
        if (b.lane_class()) m.boundaries.push_back(b);
    return m;
}

// The town's OSM ways as the generator draws them (true centre lines), junctions as shared end nodes.
std::vector<LaneletRoad> true_roads(const host::world::Town& town) {
    std::vector<LaneletRoad> roads;
    std::int64_t fresh = 1000000;
    for (std::size_t i = 0; i < town.roads.size(); ++i) {
        const auto& r = town.roads[i];
        LaneletRoad lr;
        lr.way_id = static_cast<std::int64_t>(i) + 1;
        lr.centre_local = r.centre_local;
        lr.node_ids = {r.from_junction >= 0 ? r.from_junction + 1 : ++fresh,
                       r.to_junction >= 0 ? r.to_junction + 1 : ++fresh};
        lr.oneway = r.oneway || r.roundabout ? host::osm::Oneway::kForward : host::osm::Oneway::kNo;
        lr.roundabout = r.roundabout;
        lr.lanes = r.lanes();
        if (!r.oneway && r.lanes() > 2) lr.lanes_forward = r.lanes_forward, lr.lanes_backward = r.lanes_backward;
        lr.width_m = r.lanes() * 3.5;  // host/tiling's rule for a way with a lanes tag and no width
        roads.push_back(std::move(lr));
    }
    return roads;
}

// The town's simulated OSM (offsets, displaced junctions, simplified geometry) read back as the product reads
// OSM: host/osm read_roads, widths by host/tiling road_width_m.
std::vector<LaneletRoad> simulated_roads(const host::world::Town& town, std::uint64_t seed) {
    host::world::OsmErrorConfig oc;
    oc.seed = seed;
    const auto osm = host::world::simulate_osm(town.roads, town.junctions, oc);
    const host::geo::LocalFrame frame(town.map.crs.origin);
    const std::string path =
        (std::filesystem::temp_directory_path() / ("sio_lanelet_town_roads_" + std::to_string(seed) + ".osm")).string();
    host::world::write_osm_xml(
        osm, [&](const Eigen::Vector2d& p) { return frame.to_wgs84(p); }, "lanelet test", path);
    const auto set = host::osm::read_roads(path);
    std::filesystem::remove(path);
    std::vector<LaneletRoad> roads;
    for (const auto& r : set.roads)
        roads.push_back(host::lanelet::lanelet_road(r, frame, host::tiling::road_width_m(r, {})));
    return roads;
}

host::lanelet::ScoreConfig town_score_config() {
    host::lanelet::ScoreConfig sc;
    sc.kinds = {"driving"};  // car lanes (the towns' cycle tracks are "biking")
    return sc;
}

struct Rebuilt {
    host::lanelet::Score score, exported;
    host::lanelet::LaneletStats stats;
};

// name: a file name part unique to the caller (ctest runs test cases in parallel processes).
Rebuilt rebuild(const host::world::Town& town, const std::vector<LaneletRoad>& roads, const std::string& name) {
    Map built = painted_lines(town.map);
    Rebuilt run;
    run.stats = host::lanelet::build_lanelets(built, roads);
    run.score = host::lanelet::score_lanelets(town.map, built, town_score_config());
    // The routing a Lanelet2 user gets: the export read back, successors from shared end nodes.
    const std::string path = (std::filesystem::temp_directory_path() / ("sio_lanelet_town_" + name + ".osm")).string();
    host::hdmap::write_lanelet2(built, path);
    host::hdmap::ReadOptions ro;
    ro.origin = built.crs.origin;
    const Map back = host::hdmap::read_lanelet2(path, ro);
    std::filesystem::remove(path);
    run.exported = host::lanelet::score_lanelets(town.map, back, town_score_config());
    return run;
}

// Issue 24's targets: >= 95 % of the true lanes matched, >= 90 % of the successor pairs, >= 90 % of the routes;
// the Lanelet2 export read back (successors from shared nodes only) routes as the built map does.
void expect_targets(const Rebuilt& r, std::uint64_t seed) {
    EXPECT_GE(r.score.lane_share(), 0.95) << "seed " << seed;
    EXPECT_GE(r.score.pair_share(), 0.90) << "seed " << seed;
    EXPECT_GE(r.score.route_share(), 0.90) << "seed " << seed;
    EXPECT_EQ(r.exported.pairs_found, r.score.pairs_found) << "seed " << seed;
    EXPECT_GE(r.exported.route_share(), r.score.route_share() - 0.01) << "seed " << seed;
}

TEST(LaneletTown, RebuildsTheTownsLanesFromPaintAndTrueRoads) {
    for (std::uint64_t seed : {1, 2, 3}) {
        host::world::TownConfig tc;
        tc.seed = seed;
        const auto town = host::world::generate_town(tc);
        const Rebuilt r = rebuild(town, true_roads(town), "true_" + std::to_string(seed));
        std::printf("town seed %llu, true roads: %s\n  export read back: %s\n", static_cast<unsigned long long>(seed),
                    host::lanelet::to_string(r.score).c_str(), host::lanelet::to_string(r.exported).c_str());
        expect_targets(r, seed);
    }
}

TEST(LaneletTown, RebuildsTheTownsLanesFromPaintAndSimulatedOsm) {
    for (std::uint64_t seed : {1, 2, 3}) {
        host::world::TownConfig tc;
        tc.seed = seed;
        const auto town = host::world::generate_town(tc);
        const Rebuilt r = rebuild(town, simulated_roads(town, seed), "sim_" + std::to_string(seed));
        std::printf("town seed %llu, simulated OSM: %s\n  export read back: %s\n",
                    static_cast<unsigned long long>(seed), host::lanelet::to_string(r.score).c_str(),
                    host::lanelet::to_string(r.exported).c_str());
        expect_targets(r, seed);
    }
}

}  // namespace
