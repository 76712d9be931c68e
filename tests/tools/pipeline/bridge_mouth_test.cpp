// build_lane_map bridges a line's gaps except at the mouth of another road, where the paint stops: a T-junction
// with the main road's edge line broken at the side road's mouth (not bridged) and its far line broken by an
// occlusion the side road does not reach (bridged).
#include "tools/pipeline/stages.h"

#include <gtest/gtest.h>

namespace {
using namespace pipeline;

host::mapper::MappedLane piece(double x0, double x1, double y) {
    host::mapper::MappedLane l;
    for (double x = x0; x <= x1 + 1e-9; x += 1.0) l.points_local.push_back({x, y});
    l.lane_class = 1;
    l.confidence = 0.9;
    l.road_id = 1;
    l.road_ids = {1};
    l.n_points = 400;
    return l;
}

// Way 1 runs east along y = 0, 7 m wide; way 2 leaves it southwards from (0, 0).
Region t_junction() {
    std::vector<host::tiling::LocalRoad> roads(2);
    roads[0].way_id = 1;
    roads[0].points_local = {{-60.0, 0.0}, {60.0, 0.0}};
    roads[0].width_m = 7.0;
    roads[1].way_id = 2;
    roads[1].points_local = {{0.0, 0.0}, {0.0, -40.0}};
    roads[1].width_m = 7.0;
    const host::geo::LatLon origin{48.0, 11.0};
    const host::geo::LocalFrame frame(origin);
    return Region{origin, frame, host::tiling::make_road_network(std::move(roads), frame)};
}

size_t lines_near(const host::hdmap::Map& map, double y) {
    size_t n = 0;
    for (const auto& b : map.boundaries) n += std::abs(b.points_local.front().y() - y) < 0.5;
    return n;
}

TEST(BridgeMouth, AGapAtASideRoadsMouthStaysAGapAnOcclusionIsBridged) {
    const Region region = t_junction();
    const std::vector<host::mapper::MappedLane> lanes = {piece(-50.0, -4.0, -3.5), piece(4.0, 50.0, -3.5),
                                                         piece(-50.0, -3.0, 3.5), piece(3.0, 50.0, 3.5)};
    host::mapper::MapperConfig cfg;
    const host::hdmap::Map map = build_lane_map(lanes, cfg, region);
    EXPECT_EQ(lines_near(map, -3.5), 2u);  // the near edge line stops at the mouth on both sides
    EXPECT_EQ(lines_near(map, 3.5), 1u);   // the far line is one line
    cfg.bridge_road_mouths = 1;
    const host::hdmap::Map bridged = build_lane_map(lanes, cfg, region);
    EXPECT_EQ(lines_near(bridged, -3.5), 1u);
    EXPECT_EQ(lines_near(bridged, 3.5), 1u);
}

TEST(BridgeMouth, AParallelRoadBesideTheGapDoesNotStopTheBridge) {
    // A service road (way 3) beside the carriageway, its centre 2 m off the line and parallel to it, with the
    // carriageway's own next way (way 4) continuing along the line: neither is a mouth.
    std::vector<host::tiling::LocalRoad> roads(3);
    roads[0].way_id = 1;
    roads[0].points_local = {{-60.0, 0.0}, {0.0, 0.0}};
    roads[0].width_m = 7.0;
    roads[1].way_id = 4;
    roads[1].points_local = {{0.0, 0.0}, {60.0, 0.0}};
    roads[1].width_m = 7.0;
    roads[2].way_id = 3;
    roads[2].points_local = {{-60.0, 5.5}, {60.0, 5.5}};
    roads[2].width_m = 5.0;
    const host::geo::LatLon origin{48.0, 11.0};
    const host::geo::LocalFrame frame(origin);
    const Region region{origin, frame, host::tiling::make_road_network(std::move(roads), frame)};
    const host::hdmap::Map map = build_lane_map({piece(-50.0, -3.0, 3.5), piece(3.0, 50.0, 3.5)}, {}, region);
    EXPECT_EQ(lines_near(map, 3.5), 1u);
}

}  // namespace
