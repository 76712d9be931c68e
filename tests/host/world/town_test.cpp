// Procedural towns: structure of the network and map, and the whole town read back through the input path.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>
#include <utility>
#include <vector>

#include "host/hdmap/io.h"
#include "host/imagery/geotiff.h"
#include "host/osm/osm.h"
#include "host/world/mosaic.h"
#include "host/world/town_io.h"
#include "world_fixtures.h"

namespace {

using namespace host::world;
using host::hdmap::BoundaryType;

// The boundaries whose type differs between two towns of one seed, as (before, after); the towns must have the
// same network, lanes and boundary geometry (the marking options change types only).
std::vector<std::pair<BoundaryType, BoundaryType>> retyped(const Town& plain, const Town& varied) {
    EXPECT_EQ(plain.map.lanes.size(), varied.map.lanes.size());
    EXPECT_EQ(plain.map.boundaries.size(), varied.map.boundaries.size());
    std::vector<std::pair<BoundaryType, BoundaryType>> out;
    if (plain.map.boundaries.size() != varied.map.boundaries.size()) return out;
    for (std::size_t i = 0; i < plain.map.boundaries.size(); ++i) {
        const auto &a = plain.map.boundaries[i], &b = varied.map.boundaries[i];
        EXPECT_EQ(a.points_local, b.points_local);
        if (a.type != b.type) out.push_back({a.type, b.type});
    }
    return out;
}

// The town the marking-option tests vary: seed 3, 3 km of road.
TownConfig marking_test_config() {
    TownConfig cfg;
    cfg.seed = 3;
    cfg.target_road_length_m = 3000;
    return cfg;
}

TEST(Town, CentreLineSharesGiveSingleYellowLinesOnTwoLaneStreets) {
    TownConfig cfg = marking_test_config();
    const Town plain = generate_town(cfg);
    cfg.broken_yellow_share = 0.35, cfg.solid_yellow_share = 0.15;
    const Town varied = generate_town(cfg);
    std::map<BoundaryType, int> types;
    for (const auto& b : varied.map.boundaries) ++types[b.type];
    EXPECT_GT(types[BoundaryType::kYellowBroken], 0) << "broken yellow centre lines (passing allowed)";
    EXPECT_GT(types[BoundaryType::kYellowSolid], 0);
    EXPECT_GT(types[BoundaryType::kDoubleYellow], 0) << "the rest, and the wider streets";
    // Only the centre lines' types differ: the same network, lanes and boundary geometry.
    for (const auto& [from, to] : retyped(plain, varied)) EXPECT_EQ(from, BoundaryType::kDoubleYellow);
    cfg.broken_yellow_share = 0.9;  // 0.9 + 0.15 > 1
    EXPECT_THROW(generate_town(cfg), Error);
}

TEST(Town, EdgeLineShareLeavesStreetsWithBareKerbs) {
    TownConfig cfg = marking_test_config();
    const Town plain = generate_town(cfg);
    cfg.edge_line_share = 0.5;
    const Town half = generate_town(cfg);
    // Only outer edges change, from white solid to kerb; the network, lanes and geometry stay.
    int solid = 0, kerbs = 0;
    for (const auto& b : plain.map.boundaries) solid += b.type == BoundaryType::kWhiteSolid;
    for (const auto& [from, to] : retyped(plain, half)) {
        EXPECT_EQ(from, BoundaryType::kWhiteSolid);
        EXPECT_EQ(to, BoundaryType::kCurb);
        EXPECT_FALSE(host::hdmap::lane_class(to).has_value()) << "a kerb is no lane marking: no label";
        ++kerbs;
    }
    EXPECT_GT(kerbs, solid / 5);
    EXPECT_LT(kerbs, solid * 4 / 5);
    cfg.edge_line_share = 1.5;
    EXPECT_THROW(generate_town(cfg), Error);
}

TEST(Town, UnmarkedShareLeavesTwoLaneStreetsWithoutPaint) {
    TownConfig cfg = marking_test_config();
    const Town plain = generate_town(cfg);
    cfg.unmarked_share = 0.6;
    const Town bare = generate_town(cfg);
    // Only types change: a double yellow centre line becomes no line, white solid edges become kerbs; neither
    // is a lane marking, so those streets have no label at all.
    int centres = 0, edges = 0;
    for (const auto& [from, to] : retyped(plain, bare)) {
        if (from == BoundaryType::kDoubleYellow) {
            EXPECT_EQ(to, BoundaryType::kNone);
            ++centres;
        } else {
            EXPECT_EQ(from, BoundaryType::kWhiteSolid);
            EXPECT_EQ(to, BoundaryType::kCurb);
            ++edges;
        }
        EXPECT_FALSE(host::hdmap::lane_class(to).has_value());
    }
    EXPECT_GT(centres, 0);
    EXPECT_EQ(edges, 2 * centres) << "both edges of each unmarked street";
    int plain_double = 0;
    for (const auto& b : plain.map.boundaries) plain_double += b.type == BoundaryType::kDoubleYellow;
    EXPECT_LT(centres, plain_double) << "wider streets keep their paint";
    cfg.unmarked_share = -0.1;
    EXPECT_THROW(generate_town(cfg), Error);
}

TEST(Town, CycleTrackShareAddsTwoWayCycleTracksInsideTheKerb) {
    TownConfig cfg = marking_test_config();
    const Town plain = generate_town(cfg);
    cfg.cycle_track_share = 0.5;
    const Town town = generate_town(cfg);
    const auto& bs = town.map.boundaries;
    auto distance_to = [&](int boundary, const Eigen::Vector2d& p) {
        return host::world::distance_to(bs[static_cast<std::size_t>(boundary)].points_local, p);
    };
    auto mid = [](const host::hdmap::Lane& l) { return l.centerline_local[l.centerline_local.size() / 2]; };
    auto dir = [](const host::hdmap::Lane& l) {
        return Eigen::Vector2d(l.centerline_local.back() - l.centerline_local.front());
    };
    // Bike lanes come in pairs sharing a broken yellow line: the inner one between the street's white solid edge
    // and the yellow, the outer one between the yellow and a white solid edge; each 1.3-1.8 m wide; the pair
    // runs in opposite directions.
    std::map<int, std::vector<const host::hdmap::Lane*>> by_yellow;
    int bike = 0;
    for (const auto& l : town.map.lanes) {
        if (l.kind != "biking") continue;
        ++bike;
        ASSERT_EQ(l.left.size(), 1u);
        ASSERT_EQ(l.right.size(), 1u);
        EXPECT_FALSE(l.is_intersection);
        EXPECT_EQ(bs[static_cast<std::size_t>(l.left[0])].type == BoundaryType::kYellowBroken,
                  bs[static_cast<std::size_t>(l.right[0])].type == BoundaryType::kWhiteSolid);
        const int yellow =
            bs[static_cast<std::size_t>(l.left[0])].type == BoundaryType::kYellowBroken ? l.left[0] : l.right[0];
        EXPECT_EQ(bs[static_cast<std::size_t>(yellow)].type, BoundaryType::kYellowBroken);
        const int other = yellow == l.left[0] ? l.right[0] : l.left[0];
        EXPECT_EQ(bs[static_cast<std::size_t>(other)].type, BoundaryType::kWhiteSolid);
        const double w = 2 * distance_to(yellow, mid(l));
        EXPECT_GE(w, 1.3 - 0.05);
        EXPECT_LE(w, 1.8 + 0.05);
        EXPECT_NEAR(distance_to(other, mid(l)), 0.5 * w, 0.05);
        by_yellow[yellow].push_back(&l);
    }
    EXPECT_GT(bike, 0);
    EXPECT_EQ(static_cast<std::size_t>(bike), 2 * by_yellow.size());
    for (const auto& [yellow, pair] : by_yellow) {
        ASSERT_EQ(pair.size(), 2u);
        EXPECT_LT(dir(*pair[0]).dot(dir(*pair[1])), 0) << "one bike lane each way";
    }
    // The plain town has neither; its OSM ways count the bike lanes, one more each way, on as many streets as
    // have a cycle track.
    for (const auto& l : plain.map.lanes) EXPECT_NE(l.kind, "biking");
    int yellow_broken_plain = 0;
    for (const auto& b : plain.map.boundaries) yellow_broken_plain += b.type == BoundaryType::kYellowBroken;
    EXPECT_EQ(yellow_broken_plain, 0);
    ASSERT_EQ(plain.roads.size(), town.roads.size());
    std::size_t wider = 0;
    for (std::size_t r = 0; r < plain.roads.size(); ++r) {
        const int extra_fwd = town.roads[r].lanes_forward - plain.roads[r].lanes_forward;
        const int extra_bwd = town.roads[r].lanes_backward - plain.roads[r].lanes_backward;
        EXPECT_EQ(extra_fwd, extra_bwd);
        EXPECT_TRUE(extra_fwd == 0 || extra_fwd == 1);
        wider += extra_fwd == 1;
    }
    EXPECT_EQ(wider, by_yellow.size());
    cfg.cycle_track_share = 1.5;
    EXPECT_THROW(generate_town(cfg), Error);
    cfg.cycle_track_share = 0.5, cfg.cycle_lane_width_min_m = 2.0, cfg.cycle_lane_width_max_m = 1.5;
    EXPECT_THROW(generate_town(cfg), Error);
}

TEST(Town, LaneWidthsFollowTheConfiguredRange) {
    // Each lane's centre line lies half a lane width from its left boundary: measured at the middle point of
    // every street lane, the widths stay within the range.
    for (const auto& [lo, hi] : {std::pair{2.6, 2.8}, std::pair{3.9, 4.2}}) {
        TownConfig cfg;
        cfg.seed = 5;
        cfg.target_road_length_m = 2000;
        cfg.lane_width_min_m = lo, cfg.lane_width_max_m = hi;
        const Town town = generate_town(cfg);
        int measured = 0;
        for (const auto& lane : town.map.lanes) {
            // Streets only ("road-<i>"): the roundabout's ring lanes have a fixed width of their own.
            if (lane.road_id.rfind("road-", 0) != 0 || lane.is_intersection || lane.left.size() != 1 ||
                lane.centerline_local.size() < 3)
                continue;
            const Eigen::Vector2d p = lane.centerline_local[lane.centerline_local.size() / 2];
            double d = 1e9;
            for (const Eigen::Vector2d& q : town.map.boundaries[static_cast<std::size_t>(lane.left[0])].points_local)
                d = std::min(d, (q - p).norm());
            EXPECT_GE(2 * d, lo - 0.1);
            EXPECT_LE(2 * d, hi + 0.1);
            ++measured;
        }
        EXPECT_GT(measured, 10);
    }
}

TEST(Town, HasTheRequiredRoadFeatures) {
    TownConfig cfg;
    cfg.seed = 3;
    cfg.target_road_length_m = 3000;
    const Town town = generate_town(cfg);
    EXPECT_GE(town.road_length_m(), 3000.0 * 0.85);
    int lanes_max = 0, roundabout = 0, oneway = 0, two_way = 0;
    for (const CentrelineRoad& r : town.roads) {
        lanes_max = std::max({lanes_max, r.lanes_forward, r.lanes_backward});
        roundabout += r.roundabout;
        (r.oneway ? oneway : two_way) += 1;
    }
    EXPECT_GE(lanes_max, 3);
    EXPECT_LE(lanes_max, 4);
    EXPECT_GE(roundabout, 3) << "the ring is mapped as one way per arc";
    EXPECT_GT(two_way, 0);
    // Junction degrees: T (3) and X (4) junctions among the road ends.
    std::map<int, int> degree;
    for (const CentrelineRoad& r : town.roads)
        if (!r.roundabout) ++degree[r.from_junction], ++degree[r.to_junction];
    std::set<int> degrees;
    for (auto [j, d] : degree)
        if (j >= 0) degrees.insert(d);
    EXPECT_TRUE(degrees.count(3)) << "a T-junction";
    EXPECT_TRUE(degrees.count(4)) << "an X-junction";
    // Boundary types: double yellow centres, white broken between lanes, white solid edges, unpainted junctions.
    std::map<BoundaryType, int> types;
    for (const auto& b : town.map.boundaries) ++types[b.type];
    EXPECT_GT(types[BoundaryType::kDoubleYellow], 0);
    EXPECT_EQ(types[BoundaryType::kYellowBroken] + types[BoundaryType::kYellowSolid], 0)
        << "default: double yellow only";
    EXPECT_GT(types[BoundaryType::kWhiteBroken], 0);
    EXPECT_GT(types[BoundaryType::kWhiteSolid], 0);
    EXPECT_GT(types[BoundaryType::kNone], 0);
    int junction_lanes = 0;
    for (const auto& l : town.map.lanes) {
        ASSERT_FALSE(l.left.empty());
        ASSERT_FALSE(l.right.empty());
        ASSERT_GE(l.centerline_local.size(), 2u);
        if (l.is_intersection) {
            ++junction_lanes;
            for (int b : l.left) EXPECT_EQ(town.map.boundaries[static_cast<std::size_t>(b)].type, BoundaryType::kNone);
            EXPECT_FALSE(l.successors.empty());
        }
    }
    EXPECT_GT(junction_lanes, 20);
    // Every lane's centre lies between its sides: about half a lane from each.
    for (const auto& l : town.map.lanes) {
        if (l.is_intersection) continue;
        const auto& c = l.centerline_local[l.centerline_local.size() / 2];
        const double dl = distance_to(town.map.boundaries[static_cast<std::size_t>(l.left[0])].points_local, c);
        EXPECT_GT(dl, 1.2);
        EXPECT_LT(dl, 2.6);
    }
    // Successors connect: the next lane starts where this one ends.
    for (const auto& l : town.map.lanes)
        for (int s : l.successors)
            EXPECT_LT((town.map.lanes[static_cast<std::size_t>(s)].centerline_local.front() - l.centerline_local.back())
                          .norm(),
                      0.5);
}

TEST(Town, IsDeterministicForASeed) {
    TownConfig cfg;
    cfg.seed = 12;
    cfg.target_road_length_m = 800;
    const Town a = generate_town(cfg), b = generate_town(cfg);
    EXPECT_EQ(host::hdmap::to_geojson(a.map), host::hdmap::to_geojson(b.map));
    cfg.seed = 13;
    EXPECT_NE(host::hdmap::to_geojson(a.map), host::hdmap::to_geojson(generate_town(cfg).map));
}

// The lanes reachable from lane 0 along successors and predecessors (the lane graph's weak component).
std::size_t lanes_joined_to_the_first(const host::hdmap::Map& map) {
    std::vector<std::vector<int>> adj(map.lanes.size());
    for (std::size_t l = 0; l < map.lanes.size(); ++l)
        for (int s : map.lanes[l].successors)
            adj[l].push_back(s), adj[static_cast<std::size_t>(s)].push_back(static_cast<int>(l));
    std::vector<bool> seen(map.lanes.size(), false);
    std::vector<int> stack{0};
    seen[0] = true;
    std::size_t n = 1;
    while (!stack.empty()) {
        const int v = stack.back();
        stack.pop_back();
        for (int w : adj[static_cast<std::size_t>(v)])
            if (!seen[static_cast<std::size_t>(w)]) seen[static_cast<std::size_t>(w)] = true, ++n, stack.push_back(w);
    }
    return n;
}

TEST(Town, ACountyIsItsTownsJoinedIntoOneNetwork) {
    TownConfig one;
    one.seed = 5;
    one.target_road_length_m = 2500;
    const Town town = generate_town(one);
    // A county no larger than one town is that town.
    TownConfig cfg = one;
    cfg.county_town_m = 2500;
    EXPECT_EQ(host::hdmap::to_geojson(generate_town(cfg).map), host::hdmap::to_geojson(town.map));
    // Four towns: about four times the road and the lanes, one network (the lanes reached from the first along
    // successors and predecessors are nearly all of them, so the roads between the towns are joined at both ends).
    cfg.target_road_length_m = 10000;
    const Town county = generate_town(cfg);
    EXPECT_GT(county.road_length_m(), 3.5 * town.road_length_m());
    EXPECT_LT(county.road_length_m(), 5.0 * town.road_length_m());
    // Unjoined, the first lane would reach at most its own town's lanes (a quarter of them). Not all: in a town
    // the middle lanes of the 3-4-lane main road only go straight, so where it ends at a T on the town's edge
    // (or a county's outer edge) their chains have no way on (18 of this town's 213 lanes, 2 of the county's).
    EXPECT_GT(static_cast<double>(lanes_joined_to_the_first(county.map)), 0.9 * county.map.lanes.size());
    EXPECT_GT(county.map.lanes.size(), 3 * town.map.lanes.size());
    EXPECT_NE(host::hdmap::to_geojson(county.map), host::hdmap::to_geojson(town.map));
    cfg.county_town_m = 500;  // below 1 km
    EXPECT_THROW(generate_town(cfg), Error);
    cfg.county_town_m = 20000;  // above the target
    EXPECT_THROW(generate_town(cfg), Error);
}

TEST(Town, OneBlockWorks) {
    TownConfig cfg;
    cfg.target_road_length_m = 350;
    const Town t = generate_town(cfg);
    EXPECT_GE(t.roads.size(), 3u);
    EXPECT_THROW(generate_town(TownConfig{.target_road_length_m = -1}), Error);
}

TEST(Mosaic, GeoTiffReadsBackWithTheRightGeoreferencing) {
    const Town& town = world_test::small_town();
    SceneConfig sc;
    sc.seed = 2;
    const Scene scene = build_scene(town.map, sc, town.extra_surface);
    const AerialRenderer r(scene, 2);
    const Eigen::Vector2d lo(-120, -90), hi(130, 110);
    MosaicConfig mc;
    mc.variation = {};
    const RenderedMosaic m = render_mosaic(r, lo, hi, mc);
    ASSERT_EQ(m.rgb.cols, 1000);
    ASSERT_EQ(m.rgb.rows, 800);
    const std::string path = (std::filesystem::temp_directory_path() / "sio_world_mosaic_test.tif").string();
    write_mosaic_geotiff(m, town.map.crs, path, 95);
    host::imagery::GeoTiffSource src(path);
    const auto gt = src.geotransform();
    EXPECT_NEAR(gt[0], -120.0, 1e-9);
    EXPECT_NEAR(gt[3], 110.0, 1e-9);
    EXPECT_NEAR(gt[1], 0.25, 1e-12);
    EXPECT_NEAR(gt[5], -0.25, 1e-12);
    // A rotated tile read through the real input path matches the renderer's own picture of it.
    const host::geo::LocalFrame frame = town.map.frame();
    host::geo::TileGeometry t;
    t.centre_local = {10, 5};
    t.heading_rad = 0.6;
    const auto read = src.read_tile(frame, t);
    ASSERT_TRUE(read) << read.reason;
    const cv::Mat direct = r.render(t, {});
    const double mad = cv::norm(*read.image, direct, cv::NORM_L1) / direct.total() / 3;
    EXPECT_LT(mad, 12.0) << "mean abs difference (resampling + JPEG)";
    // The same tile 5 m off is clearly different: the comparison would notice a georeferencing error.
    t.centre_local.x() += 5;
    EXPECT_GT(cv::norm(*read.image, r.render(t, {}), cv::NORM_L1) / direct.total() / 3, mad + 5.0);
    std::filesystem::remove(path);
}

// The acceptance run: a >= 3 km town written and read back through the imagery and OSM inputs.
TEST(Town, WrittenTownReadsBackThroughTheInputs) {
    const std::string dir = (std::filesystem::temp_directory_path() / "sio_world_town_test").string();
    TownWriteConfig cfg;
    cfg.town.seed = 21;
    cfg.town.target_road_length_m = 3000;
    const TownFiles f = write_town(cfg, dir);
    EXPECT_GE(f.road_length_m, 3000.0 * 0.85);
    const host::osm::RoadSet roads = host::osm::read_roads(f.roads_osm);
    EXPECT_EQ(static_cast<int>(roads.roads.size()), f.osm_ways);
    host::imagery::GeoTiffSource src(f.imagery_tif);
    const host::imagery::Bounds b = src.bounds_wgs84();
    double osm_length_m = 0;
    for (const auto& r : roads.roads) {
        osm_length_m += host::osm::length_m(r.geometry);
        for (const auto& p : r.geometry) EXPECT_TRUE(b.contains(p)) << "road " << r.way_id << " outside the imagery";
        EXPECT_TRUE(r.lanes.has_value());
    }
    EXPECT_NEAR(osm_length_m, f.road_length_m, 0.05 * f.road_length_m);
    const host::hdmap::Map gt = host::hdmap::read_geojson(f.map_geojson);
    EXPECT_GT(gt.lanes.size(), 50u);
    std::filesystem::remove_all(dir);
}

}  // namespace
