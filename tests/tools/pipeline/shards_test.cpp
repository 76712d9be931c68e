// Shard layouts (tools/pipeline/shards.h): a wide street grid cut into shards of equal road length. Bisected and
// Hilbert shards are compact patches; west-to-east strips of the same region are long and thin.
#include "tools/pipeline/shards.h"

#include "tools/pipeline/files.h"
#include "tools/pipeline/stages.h"
#include "temp_dir.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <sstream>
#include <utility>

namespace {

using host::tiling::LocalRoad;

// A street grid of width_m x height_m with a street every block_m; each block edge is its own OSM way, and
// every tenth way comes in two pieces (a way split at a node), which must stay in one shard.
host::tiling::RoadNetwork street_grid(double width_m, double height_m, double block_m) {
    std::vector<LocalRoad> roads;
    int64_t id = 1;
    const auto add = [&](Eigen::Vector2d a, Eigen::Vector2d b) {
        if (id % 10 == 0) {
            const Eigen::Vector2d m = 0.5 * (a + b);
            roads.push_back({id, {a, m}, 7.0, {}, {}, 0.0});
            roads.push_back({id, {m, b}, 7.0, {}, {}, 0.0});
        } else {
            roads.push_back({id, {a, b}, 7.0, {}, {}, 0.0});
        }
        ++id;
    };
    for (double y = 0; y <= height_m; y += block_m)
        for (double x = 0; x + block_m <= width_m; x += block_m) add({x, y}, {x + block_m, y});
    for (double x = 0; x <= width_m; x += block_m)
        for (double y = 0; y + block_m <= height_m; y += block_m) add({x, y}, {x, y + block_m});
    return host::tiling::make_road_network(std::move(roads), host::geo::LocalFrame({48.0, 11.0}));
}

struct Extent {
    double min_x = 1e300, min_y = 1e300, max_x = -1e300, max_y = -1e300, length_m = 0;
    double aspect() const { return std::max(max_x - min_x, max_y - min_y) / std::min(max_x - min_x, max_y - min_y); }
};

std::vector<Extent> extents(const host::tiling::RoadNetwork& net, const std::vector<int>& shard, int count) {
    std::vector<Extent> e(count);
    for (size_t r = 0; r < net.roads.size(); ++r) {
        Extent& x = e[shard[r]];
        x.length_m += net.roads[r].length_m;
        for (const auto& p : net.roads[r].points_local) {
            x.min_x = std::min(x.min_x, p.x()), x.max_x = std::max(x.max_x, p.x());
            x.min_y = std::min(x.min_y, p.y()), x.max_y = std::max(x.max_y, p.y());
        }
    }
    return e;
}

double max_aspect(const std::vector<Extent>& e) {
    double m = 0;
    for (const auto& x : e) m = std::max(m, x.aspect());
    return m;
}

double mean_aspect(const std::vector<Extent>& e) {
    double sum = 0;
    for (const auto& x : e) sum += x.aspect();
    return sum / e.size();
}

std::vector<Extent> cut(const host::tiling::RoadNetwork& net, int count, pipeline::ShardLayout layout) {
    return extents(net, pipeline::shard_of_roads(net, count, layout), count);
}

// The bounding-box aspect ratios measured here (4 km x 1 km, 16 shards): strips 3.33 each; hilbert mean 1.5,
// worst 4 (a shard straddling a jump of the curve); bisect 1.0 each (500 m squares).
TEST(ShardLayout, ShardsOfAWideRegionAreRounderThanStrips) {
    const auto net = street_grid(4000, 1000, 100);  // 4:1
    constexpr int kShards = 16;
    const auto strips = cut(net, kShards, pipeline::ShardLayout::strips);
    const auto hilbert = cut(net, kShards, pipeline::ShardLayout::hilbert);
    const auto bisect = cut(net, kShards, pipeline::ShardLayout::bisect);
    // Strips of a 4 km x 1 km region cut 16 ways are about 250 m x 1 km.
    EXPECT_GE(mean_aspect(strips), 3.0);
    EXPECT_LE(mean_aspect(hilbert), 2.0);
    EXPECT_LE(max_aspect(bisect), 1.5) << "strips " << max_aspect(strips) << ", hilbert " << max_aspect(hilbert);
    for (const auto* layout : {&strips, &hilbert, &bisect}) {
        double total = 0;
        for (const auto& x : *layout) total += x.length_m;
        for (const auto& x : *layout) EXPECT_NEAR(x.length_m, total / kShards, 100.0);  // within one way's length
    }
}

// Any count, odd ones too (bisection splits 13 as 6 + 7, and so on): 13 shards of a 4:1 region. Measured: bisect
// mean 1.68 (worst 3.33: a shard of a 3-way split), strips mean 3.01.
TEST(ShardLayout, BisectionKeepsShardsRoundForOddCounts) {
    const auto net = street_grid(4000, 1000, 100);
    constexpr int kShards = 13;
    const auto bisect = cut(net, kShards, pipeline::ShardLayout::bisect);
    const auto strips = cut(net, kShards, pipeline::ShardLayout::strips);
    EXPECT_LE(mean_aspect(bisect), 2.0);
    EXPECT_GE(mean_aspect(strips), 2.5);
    double total = 0;
    for (const auto& x : bisect) total += x.length_m;
    for (const auto& x : bisect) EXPECT_NEAR(x.length_m, total / kShards, 200.0);
}

TEST(ShardLayout, EveryWayStaysWholeInOneShard) {
    const auto net = street_grid(2000, 2000, 100);
    for (const auto layout :
         {pipeline::ShardLayout::bisect, pipeline::ShardLayout::hilbert, pipeline::ShardLayout::strips}) {
        const std::vector<int> shard = pipeline::shard_of_roads(net, 7, layout);
        std::map<int64_t, std::set<int>> of_way;
        for (size_t r = 0; r < net.roads.size(); ++r) of_way[net.roads[r].way_id].insert(shard[r]);
        for (const auto& [id, s] : of_way) EXPECT_EQ(s.size(), 1u) << "way " << id;
        EXPECT_EQ(std::set<int>(shard.begin(), shard.end()).size(), 7u);  // no shard left empty
    }
}

TEST(ShardLayout, HilbertIndexWalksNeighbouringCells) {
    constexpr int kOrder = 3;  // 8 x 8 cells
    std::map<uint64_t, std::pair<int, int>> cell_at;
    for (uint32_t x = 0; x < 8; ++x)
        for (uint32_t y = 0; y < 8; ++y) cell_at[pipeline::hilbert_index(x, y, kOrder)] = {int(x), int(y)};
    ASSERT_EQ(cell_at.size(), 64u);
    EXPECT_EQ(cell_at.rbegin()->first, 63u);
    for (uint64_t d = 1; d < 64; ++d) {
        const auto [x0, y0] = cell_at[d - 1];
        const auto [x1, y1] = cell_at[d];
        EXPECT_EQ(std::abs(x1 - x0) + std::abs(y1 - y0), 1) << "step " << d;
    }
}

TEST(ShardLayout, NamesParseAndBadOnesAreRefused) {
    EXPECT_EQ(pipeline::parse_shard_layout("hilbert"), pipeline::ShardLayout::hilbert);
    EXPECT_EQ(pipeline::parse_shard_layout("strips"), pipeline::ShardLayout::strips);
    EXPECT_STREQ(pipeline::shard_layout_name(pipeline::ShardLayout::strips), "strips");
    EXPECT_EQ(pipeline::parse_shard_layout("bisect"), pipeline::ShardLayout::bisect);
    EXPECT_THROW(pipeline::parse_shard_layout("grid"), pipeline::InputError);
}

// A shard's road_lanes.json round-trips; integers that are floats or out of range, a lane class the mapper has no
// table row for and road ids that are not a list are input errors naming the file (found by tests/fuzz,
// fuzz_road_lanes: "n_points": 1e53 was cast to size_t, undefined behaviour).
TEST(ShardLanes, RoundTripAndBadIntegersAreInputErrors) {
    host::mapper::MappedLane l;
    l.points_local = {{0.0, 0.0}, {10.5, 0.25}};
    l.lane_class = 1;
    l.confidence = 0.93;
    l.road_id = 18;
    l.road_ids = {18, 19};
    l.n_points = 4000000000ull;
    const auto back = pipeline::lanes_from_json(pipeline::lanes_to_json({l}), "x.json");
    ASSERT_EQ(back.size(), 1u);
    // The streamed file is the document's compact dump, for none, one and several lanes.
    for (const std::vector<host::mapper::MappedLane>& lanes :
         {std::vector<host::mapper::MappedLane>{}, {l}, {l, host::mapper::MappedLane{}, l}}) {
        std::ostringstream streamed;
        pipeline::write_lanes_json(lanes, streamed);
        EXPECT_EQ(streamed.str(), pipeline::lanes_to_json(lanes).dump());
    }
    EXPECT_EQ(back[0].n_points, l.n_points);
    EXPECT_EQ(back[0].road_ids, l.road_ids);
    EXPECT_EQ(back[0].points_local, l.points_local);
    for (const auto& [key, value] :
         std::vector<std::pair<std::string, nlohmann::json>>{{"n_points", 1e53},
                                                             {"n_points", -1},
                                                             {"n_points", 2.5},
                                                             {"lane_class", 7},
                                                             {"lane_class", 1e53},
                                                             {"road_id", 1e300},
                                                             {"road_ids", 5},
                                                             {"road_ids", nlohmann::json::array({1.5})}}) {
        nlohmann::json j = pipeline::lanes_to_json({l});
        j[0][key] = value;
        try {
            (void)pipeline::lanes_from_json(j, "shard/road_lanes.json");
            ADD_FAILURE() << key << " = " << value.dump() << ": no error";
        } catch (const pipeline::InputError& e) {
            EXPECT_NE(std::string(e.what()).find("shard/road_lanes.json"), std::string::npos) << e.what();
        }
    }
}

// A network shard does not parse the ground truth (the merge scores): a file that is not a map passes, a missing
// one is refused; an oracle shard and a whole run read it.
TEST(ShardInputs, OnlyOracleShardsAndWholeRunsReadTheTruth) {
    pipeline_test::TempDir tmp;
    const std::string truth = tmp.write("truth.geojson", "not a map").string();
    const host::geo::LatLon origin{48.0, 11.0};
    const host::geo::LocalFrame frame(origin);
    const pipeline::Region region{origin, frame,
                                  host::tiling::make_road_network(std::vector<host::tiling::LocalRoad>{}, frame)};
    pipeline::RunConfig c;
    c.ground_truth = truth;
    c.shard = pipeline::parse_shard("2/4");
    EXPECT_FALSE(pipeline::open_inputs(c, region, nullptr).ground_truth);
    c.ground_truth = tmp.str("missing.geojson");
    EXPECT_THROW(pipeline::open_inputs(c, region, nullptr), pipeline::InputError);
    c.ground_truth = truth;
    c.oracle = true;
    EXPECT_ANY_THROW(pipeline::open_inputs(c, region, nullptr));
    c.oracle = false;
    c.shard = {};
    EXPECT_ANY_THROW(pipeline::open_inputs(c, region, nullptr));
}

}  // namespace
