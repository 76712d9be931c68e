// RoadMapper (roads mapped as their tiles come in) against host::mapper::map_roads over all lane images at once:
// the same per-road lanes, exactly, with tiles of different roads interleaved, a way in two pieces, tiles without
// imagery and a road none of whose tiles has imagery.
#include "tools/pipeline/road_mapper.h"
#include "tools/pipeline/shards.h"

#include <gtest/gtest.h>

#include <random>

namespace {
using namespace pipeline;

// Lane images with two painted lines along the tile (columns 100-102 class 1 and 150-152 class 2), noise elsewhere.
std::vector<uint8_t> lane_probs(std::mt19937& rng) {
    std::vector<uint8_t> p(kTileProbBytes);
    const size_t plane = size_t(kTilePx) * kTilePx;
    for (int y = 0; y < kTilePx; ++y)
        for (int x = 0; x < kTilePx; ++x) {
            const size_t i = size_t(y) * kTilePx + x;
            p[i] = static_cast<uint8_t>(rng() % 40);
            p[plane + i] = x >= 100 && x <= 102 ? 250 : static_cast<uint8_t>(rng() % 30);
            p[2 * plane + i] = x >= 150 && x <= 152 ? 240 : static_cast<uint8_t>(rng() % 30);
        }
    return p;
}

// A region with the given roads (local frame, no tiles yet).
Region make_region(std::vector<host::tiling::LocalRoad> roads) {
    const host::geo::LatLon origin{48.0, 11.0};
    const host::geo::LocalFrame frame(origin);
    return Region{origin, frame, host::tiling::make_road_network(std::move(roads), frame)};
}

TEST(RoadMapper, EqualsMapRoadsOverAllImages) {
    // Four network roads: ways 5, 10 (two pieces: roads 1 and 3), 20 (no imagery on any tile); way 10 completes
    // before way 5, so the output must be put in road-id order, not in the order roads finish.
    const std::vector<std::pair<int64_t, double>> roads{{5, 0.0}, {10, 40.0}, {20, 80.0}, {10, 120.0}};
    std::vector<host::tiling::LocalRoad> local;
    for (const auto& [way, y] : roads) {
        host::tiling::LocalRoad& r = local.emplace_back();
        r.way_id = way;
        r.points_local = {{0.0, y}, {200.0, y}};
    }
    Region region = make_region(local);
    // Tiles along each road, the roads' tiles interleaved: r0 r1 r3 r0 r2 r1 ...
    const std::vector<size_t> order{0, 1, 3, 0, 2, 1, 3, 0, 2, 1, 0, 3, 1, 0};
    std::vector<size_t> seen(roads.size(), 0);
    for (size_t road : order) {
        host::tiling::TileSpec t;
        t.road = road;
        t.geometry.centre_local = {30.0 + 40.0 * double(seen[road]++), roads[road].second};
        t.geometry.heading_rad = 0.0;
        region.tiles.push_back(t);
    }
    std::mt19937 rng(5);
    std::vector<BatchTile> all;
    for (size_t i = 0; i < region.tiles.size(); ++i) {
        BatchTile b;
        b.index = static_cast<uint32_t>(i);
        b.present = region.tiles[i].road != 2 && i != 6;  // road 2 never imaged; tile 6 (road 3) not imaged
        if (b.present) b.probs = lane_probs(rng);
        all.push_back(std::move(b));
    }
    host::mapper::MapperConfig mc;

    std::vector<host::mapper::LaneImage> images;
    for (const BatchTile& b : all) {
        if (!b.present) continue;
        host::mapper::LaneImage li;
        li.width = li.height = kTilePx;
        for (uint8_t v : b.probs) li.prob.push_back(v / 255.0f);
        li.geometry = region.tiles[b.index].geometry;
        li.road_id = region.net.roads[region.tiles[b.index].road].way_id;
        images.push_back(std::move(li));
    }
    size_t want_points = 0;
    const auto want = host::mapper::map_roads(images, mc, &want_points);
    ASSERT_FALSE(want.empty());

    for (size_t batch : {1u, 3u, 5u, 14u}) {
        RoadMapper mapper(region, mc);
        for (size_t first = 0; first < all.size(); first += batch)
            mapper.add(std::vector<BatchTile>(all.begin() + std::ptrdiff_t(first),
                                              all.begin() + std::ptrdiff_t(std::min(all.size(), first + batch))));
        const auto got = mapper.finish();
        EXPECT_EQ(lanes_to_json(got).dump(), lanes_to_json(want).dump()) << "batch " << batch;
        EXPECT_EQ(mapper.lane_points(), want_points);
        EXPECT_EQ(mapper.tiles_without_imagery(), 3u);
    }
}

TEST(RoadMapper, DestroyedUnfinishedStopsItsWorker) {
    host::tiling::LocalRoad r;
    r.way_id = 1;
    r.points_local = {{0.0, 0.0}, {100.0, 0.0}};
    Region region = make_region({r});
    region.tiles.resize(2);
    RoadMapper mapper(region, host::mapper::MapperConfig{});
    BatchTile b;
    b.present = false;
    mapper.add({b});  // one of two tiles: the road never completes; the destructor must not hang
}

}  // namespace
