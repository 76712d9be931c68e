// Lanelets of single roads: lanes between the painted lines, their directions, virtual boundaries where no
// paint is seen, robustness to copies and fragments of the lines.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "host/lanelet/lanelet.h"
#include "lanelet_fixtures.h"

namespace {

using namespace lanelet_test;
using host::hdmap::Map;
using host::lanelet::build_lanelets;
using host::lanelet::LaneletRoad;
using host::osm::Oneway;

// Road lanelets (not junction ones) sorted from north to south.
std::vector<LaneAlongX> road_lanes(const Map& m) {
    std::vector<LaneAlongX> out;
    for (const auto& l : m.lanes)
        if (!l.is_intersection) out.push_back(along_x(m, l));
    std::sort(out.begin(), out.end(), [](const LaneAlongX& a, const LaneAlongX& b) { return a.y > b.y; });
    return out;
}

BoundaryType type_of(const Map& m, const std::vector<int>& side) {
    return m.boundaries[static_cast<std::size_t>(side.at(0))].type;
}

// A two-way street along x, 2 + 2 lanes of 3.3 m, lines at y = 6.6, 3.3, 0, -3.3, -6.6 where painted.
LaneletRoad two_way_road(int lanes = 4) {
    LaneletRoad r = road(7, straight({-100, 0}, {100, 0}, 50), {1, 2, 3, 4, 5}, Oneway::kNo, lanes, 3.3 * lanes);
    r.lanes_forward = lanes / 2;
    r.lanes_backward = lanes / 2;
    return r;
}

void paint(Map& m, double y, BoundaryType t) { add_line(m, straight({-100, y}, {100, y}), t, "7"); }

// The five lines of a 2 + 2 street of 3.3 m lanes centred at y = centre: kerb-side solid, broken, yellow centre.
void paint_two_way(Map& m, double centre) {
    paint(m, centre + 6.6, BoundaryType::kWhiteSolid);
    paint(m, centre + 3.3, BoundaryType::kWhiteBroken);
    paint(m, centre, BoundaryType::kDoubleYellow);
    paint(m, centre - 3.3, BoundaryType::kWhiteBroken);
    paint(m, centre - 6.6, BoundaryType::kWhiteSolid);
}

TEST(Lanelet, TwoWayRoadWithFivePaintedLinesHasTwoLanesEachWay) {
    Map m = empty_map();
    paint_two_way(m, 0.0);
    const std::vector<LaneletRoad> roads{two_way_road()};
    const auto st = build_lanelets(m, roads);
    const auto lanes = road_lanes(m);
    ASSERT_EQ(lanes.size(), 4u) << "pieces " << st.pieces;
    const double y[4] = {4.95, 1.65, -1.65, -4.95};
    const int dir[4] = {-1, -1, 1, 1};  // right-hand traffic: eastbound south of the yellow line
    for (int i = 0; i < 4; ++i) {
        EXPECT_NEAR(lanes[static_cast<std::size_t>(i)].y, y[i], 0.05) << i;
        EXPECT_EQ(lanes[static_cast<std::size_t>(i)].dir, dir[i]) << i;
    }
    EXPECT_EQ(st.pieces, 1);
    // The eastbound inner lane: yellow on its left, the broken line on its right; sides in its direction.
    for (const auto& l : m.lanes) {
        if (l.is_intersection || along_x(m, l).dir != 1 || along_x(m, l).y < -3) continue;
        EXPECT_EQ(type_of(m, l.left), BoundaryType::kDoubleYellow);
        EXPECT_EQ(type_of(m, l.right), BoundaryType::kWhiteBroken);
        const auto& r = m.boundaries[static_cast<std::size_t>(l.right[0])].points_local;
        EXPECT_GT(r.back().x(), r.front().x()) << "a boundary between same-direction lanes runs with them";
    }
}

TEST(Lanelet, LeftHandTrafficPutsTheForwardLanesLeftOfTheCentre) {
    Map m = empty_map();
    for (double y : {6.6, 3.3, 0.0, -3.3, -6.6})
        paint(m, y,
              y == 0            ? BoundaryType::kWhiteSolid
              : std::abs(y) > 5 ? BoundaryType::kWhiteSolid
                                : BoundaryType::kWhiteBroken);
    host::lanelet::LaneletConfig cfg;
    cfg.left_hand_traffic = true;
    const std::vector<LaneletRoad> roads{two_way_road()};
    build_lanelets(m, roads, cfg);
    const auto lanes = road_lanes(m);
    ASSERT_EQ(lanes.size(), 4u);
    EXPECT_EQ(lanes[0].dir, 1);
    EXPECT_EQ(lanes[1].dir, 1);
    EXPECT_EQ(lanes[2].dir, -1);
    EXPECT_EQ(lanes[3].dir, -1);
}

TEST(Lanelet, FourPaintedLinesWithAnUnpaintedCentreSplitAtTheMiddle) {
    Map m = empty_map();
    paint(m, 6.6, BoundaryType::kWhiteSolid);
    paint(m, 3.3, BoundaryType::kWhiteBroken);
    paint(m, -3.3, BoundaryType::kWhiteBroken);
    paint(m, -6.6, BoundaryType::kWhiteSolid);
    const std::vector<LaneletRoad> roads{two_way_road()};
    build_lanelets(m, roads);
    const auto lanes = road_lanes(m);
    ASSERT_EQ(lanes.size(), 4u);
    const double y[4] = {4.95, 1.65, -1.65, -4.95};
    const int dir[4] = {-1, -1, 1, 1};
    for (int i = 0; i < 4; ++i) {
        EXPECT_NEAR(lanes[static_cast<std::size_t>(i)].y, y[i], 0.05) << i;
        EXPECT_EQ(lanes[static_cast<std::size_t>(i)].dir, dir[i]) << i;
    }
}

TEST(Lanelet, UnpaintedEdgesBecomeCurbsOneLaneWidthOut) {
    Map m = empty_map();
    paint(m, 3.3, BoundaryType::kWhiteBroken);
    paint(m, 0.0, BoundaryType::kDoubleYellow);
    paint(m, -3.3, BoundaryType::kWhiteBroken);
    const std::vector<LaneletRoad> roads{two_way_road()};
    const auto st = build_lanelets(m, roads);
    const auto lanes = road_lanes(m);
    ASSERT_EQ(lanes.size(), 4u);
    EXPECT_NEAR(lanes[0].y, 4.95, 0.05);
    EXPECT_NEAR(lanes[3].y, -4.95, 0.05);
    EXPECT_EQ(st.virtual_boundaries - 2 * st.junction_lanelets, 2);
    for (const auto& l : m.lanes) {
        if (l.is_intersection || std::abs(along_x(m, l).y) < 3) continue;
        // Both outer lanes have the inner line on their left in their own driving direction.
        EXPECT_EQ(type_of(m, l.left), BoundaryType::kWhiteBroken);
        EXPECT_EQ(type_of(m, l.right), BoundaryType::kCurb);
    }
}

TEST(Lanelet, NoPaintAtAllFollowsTheOsmLaneCountAndWidth) {
    Map m = empty_map();
    const std::vector<LaneletRoad> roads{two_way_road(2)};
    build_lanelets(m, roads);
    const auto lanes = road_lanes(m);
    ASSERT_EQ(lanes.size(), 2u);
    EXPECT_NEAR(lanes[0].y, 1.65, 0.05);
    EXPECT_EQ(lanes[0].dir, -1);
    EXPECT_NEAR(lanes[1].y, -1.65, 0.05);
    EXPECT_EQ(lanes[1].dir, 1);
}

TEST(Lanelet, OneWayRoadWithThreeLanes) {
    for (const Oneway ow : {Oneway::kForward, Oneway::kBackward}) {
        Map m = empty_map();
        for (double y : {4.95, 1.65, -1.65, -4.95})
            paint(m, y, std::abs(y) > 4 ? BoundaryType::kWhiteSolid : BoundaryType::kWhiteBroken);
        const std::vector<LaneletRoad> roads{road(7, straight({-100, 0}, {100, 0}, 50), {1, 2, 3, 4, 5}, ow, 3, 9.9)};
        build_lanelets(m, roads);
        const auto lanes = road_lanes(m);
        ASSERT_EQ(lanes.size(), 3u);
        for (std::size_t i = 0; i < 3; ++i) {
            EXPECT_NEAR(lanes[i].y, 3.3 - 3.3 * static_cast<double>(i), 0.05) << i;
            EXPECT_EQ(lanes[i].dir, ow == Oneway::kForward ? 1 : -1) << i;
        }
    }
}

TEST(Lanelet, OsmLaneCountFillsALaneWhereTheOuterLineIsMissing) {
    // A one-way road tagged with three lanes whose right edge line is not painted: the paint shows two lanes
    // and a broken line on the right, so a third lane lies beyond it.
    Map m = empty_map();
    paint(m, 4.95, BoundaryType::kWhiteSolid);
    paint(m, 1.65, BoundaryType::kWhiteBroken);
    paint(m, -1.65, BoundaryType::kWhiteBroken);
    const std::vector<LaneletRoad> roads{
        road(7, straight({-100, 0}, {100, 0}, 50), {1, 2, 3, 4, 5}, Oneway::kForward, 3, 9.9)};
    build_lanelets(m, roads);
    const auto lanes = road_lanes(m);
    ASSERT_EQ(lanes.size(), 3u);
    EXPECT_NEAR(lanes[2].y, -3.3, 0.05);
}

// A stretch of a one-way ring (junction=roundabout; straight here, the rule does not need the curve), one lane
// of 4 m tagged, along x; lines at the given y.
std::vector<LaneAlongX> ring_lanes(const std::vector<double>& lines, bool roundabout, bool left_hand = false) {
    Map m = empty_map();
    for (double y : lines) paint(m, y, BoundaryType::kWhiteSolid);
    LaneletRoad r = road(7, straight({-100, 0}, {100, 0}, 50), {1, 2, 3, 4, 5}, Oneway::kForward, 1, 4.0);
    r.roundabout = roundabout;
    host::lanelet::LaneletConfig cfg;
    cfg.left_hand_traffic = left_hand;
    build_lanelets(m, std::vector<LaneletRoad>{r}, cfg);
    return road_lanes(m);
}

TEST(Lanelet, ARingsLoneLineNearItsWayIsTheIslandEdge) {
    // The ring's OSM line drawn 0.4 m inside the island's edge, the outer edge unseen (it breaks at every entry
    // and exit). An ordinary one-way road puts its lane on the OSM side of a lone edge line; on a ring the line
    // is the island's edge and the lane lies beyond it, away from the island (left of the traffic in right-hand
    // traffic, right of it in left-hand traffic).
    const auto plain = ring_lanes({-0.4}, false);
    ASSERT_EQ(plain.size(), 1u);
    EXPECT_NEAR(plain[0].y, 1.6, 0.05);
    const auto ring = ring_lanes({-0.4}, true);
    ASSERT_EQ(ring.size(), 1u);
    EXPECT_NEAR(ring[0].y, -2.4, 0.05);
    EXPECT_EQ(ring[0].dir, 1);
    const auto left_hand = ring_lanes({0.4}, true, true);  // the island on the right of the traffic
    ASSERT_EQ(left_hand.size(), 1u);
    EXPECT_NEAR(left_hand[0].y, 2.4, 0.05);
    // A line over a lane's width beyond the OSM line on the outer side is the outer edge: the lane lies inside it.
    const auto outer = ring_lanes({-4.5}, true);
    ASSERT_EQ(outer.size(), 1u);
    EXPECT_NEAR(outer[0].y, -2.5, 0.05);
}

TEST(Lanelet, ARingsFlareBeyondItsTaggedLanesIsNoLane) {
    // The island's edge, the ring's outer edge and, 3.3 m further out, the kerb of an exit's flare: two lanes of
    // paint on a ring tagged with one. The ring's lanes count from the island; the flare is the junction's.
    const auto plain = ring_lanes({2.0, -2.0, -5.3}, false);
    EXPECT_EQ(plain.size(), 2u);
    const auto ring = ring_lanes({2.0, -2.0, -5.3}, true);
    ASSERT_EQ(ring.size(), 1u);
    EXPECT_NEAR(ring[0].y, 0.0, 0.05);
}

// Copies of every line 0.25 m off, each line broken into pieces with gaps, a 20 m stretch of one line missing,
// and short stray fragments: the same four lanes.
TEST(Lanelet, DuplicatedAndFragmentedLinesGiveTheSameLanelets) {
    Map clean = empty_map();
    const double ys[5] = {6.6, 3.3, 0.0, -3.3, -6.6};
    const BoundaryType ts[5] = {BoundaryType::kWhiteSolid, BoundaryType::kWhiteBroken, BoundaryType::kDoubleYellow,
                                BoundaryType::kWhiteBroken, BoundaryType::kWhiteSolid};
    for (int i = 0; i < 5; ++i) paint(clean, ys[i], ts[i]);
    Map noisy = empty_map();
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < 5; ++i) {
        for (double copy : {0.0, 0.25}) {
            double x = -100;
            while (x < 100) {
                const double len = 15 + 25 * u(rng), gap = 1 + 4 * u(rng);
                const double x1 = std::min(100.0, x + len);
                const bool hole = i == 1 && copy == 0.0 && x > 0 && x < 30;  // one line missing for a stretch
                if (!hole && (copy == 0.0 || u(rng) < 0.7))
                    add_line(noisy, straight({x, ys[i] + copy + 0.05 * u(rng)}, {x1, ys[i] + copy}, 2.0), ts[i], "7");
                x = x1 + gap;
            }
        }
    }
    for (int k = 0; k < 6; ++k)  // stray fragments along the road
        add_line(noisy, straight({-80 + 30 * k, 2.0 - 1.1 * k}, {-78 + 30 * k, 2.0 - 1.1 * k}, 1.0),
                 BoundaryType::kWhiteSolid);
    const std::vector<LaneletRoad> roads{two_way_road()};
    build_lanelets(clean, roads);
    const auto st = build_lanelets(noisy, roads);
    const auto a = road_lanes(clean), b = road_lanes(noisy);
    ASSERT_EQ(a.size(), 4u);
    // Pieces may be cut where a line is missing; by lane position they are the same four lanes.
    std::vector<std::pair<double, int>> pa, pb;
    for (const auto& l : a) pa.push_back({std::round(l.y), l.dir});
    for (const auto& l : b) pb.push_back({std::round(l.y), l.dir});
    std::sort(pb.begin(), pb.end());
    pb.erase(std::unique(pb.begin(), pb.end()), pb.end());
    std::sort(pa.begin(), pa.end());
    EXPECT_EQ(pa, pb) << "pieces " << st.pieces;
    for (const auto& l : b) EXPECT_NEAR(std::abs(l.y), std::abs(l.y) > 3.3 ? 4.95 + 0.125 : 1.65 + 0.06, 0.3);
}

TEST(Lanelet, LinesNoRoadTakesStayAsLinesWithoutLanes) {
    Map m = empty_map();
    paint(m, 1.65, BoundaryType::kWhiteSolid);
    paint(m, -1.65, BoundaryType::kWhiteSolid);
    add_line(m, straight({0, 80}, {40, 80}), BoundaryType::kWhiteBroken);  // 80 m off the road: a car park
    const std::vector<LaneletRoad> roads{
        road(7, straight({-100, 0}, {100, 0}, 50), {1, 2, 3, 4, 5}, Oneway::kForward, 1, 3.3)};
    const auto st = build_lanelets(m, roads);
    EXPECT_EQ(st.lines_unused, 1);
    EXPECT_EQ(road_lanes(m).size(), 1u);
    int kept = 0;
    for (const auto& b : m.boundaries) kept += b.source_id == "in2" && b.points_local.front().y() == 80.0;
    EXPECT_EQ(kept, 1);
}

// A way drawn 7 m south of its street (real OSM is metres off in places; the towns' simulated error is too): the
// two northern lines lie beyond the road's reach from the way. The stations move onto the paint.
TEST(Lanelet, AWayOffItsPaintIsMovedOntoIt) {
    auto build = [](double recentre_max_m, host::lanelet::LaneletStats* st) {
        Map m = empty_map();
        paint_two_way(m, 7.0);
        host::lanelet::LaneletConfig cfg;
        cfg.recentre_max_m = recentre_max_m;
        *st = build_lanelets(m, std::vector<LaneletRoad>{two_way_road()}, cfg);
        return m;
    };
    // Sides of road lanelets that are not paint (virtual lines or guessed kerbs).
    auto unpainted_sides = [](const Map& m) {
        int n = 0;
        for (const auto& l : m.lanes)
            if (!l.is_intersection)
                for (const BoundaryType t : {type_of(m, l.left), type_of(m, l.right)})
                    n += t == BoundaryType::kNone || t == BoundaryType::kCurb;
        return n;
    };
    host::lanelet::LaneletStats st;
    const Map moved = build(8.0, &st);  // on (the default is off)
    EXPECT_EQ(st.recentred_chains, 1);
    const auto lanes = road_lanes(moved);
    ASSERT_EQ(lanes.size(), 4u) << "pieces " << st.pieces;
    const double y[4] = {11.95, 8.65, 5.35, 2.05};
    const int dir[4] = {-1, -1, 1, 1};  // split at the yellow line, not at the way
    for (int i = 0; i < 4; ++i) {
        EXPECT_NEAR(lanes[static_cast<std::size_t>(i)].y, y[i], 0.05) << i;
        EXPECT_EQ(lanes[static_cast<std::size_t>(i)].dir, dir[i]) << i;
    }
    EXPECT_EQ(unpainted_sides(moved), 0) << "every side is a painted line";
    // Without the move the two northern lines are out of reach: the lanes beside them get guessed sides.
    const Map unmoved = build(0.0, &st);
    EXPECT_EQ(st.recentred_chains, 0);
    EXPECT_GE(unpainted_sides(unmoved), 2);
}

// Paint within the carriageway keeps the road where OSM has it, whatever lies beyond: a line 12 m out (a car
// park's, a service road's) would fit only by leaving the road's own lines out.
TEST(Lanelet, ARoadOnItsPaintStaysPutBesideAStrayLine) {
    Map m = empty_map();
    paint_two_way(m, 0.0);
    paint(m, 12.0, BoundaryType::kWhiteSolid);
    const auto st = build_lanelets(m, std::vector<LaneletRoad>{two_way_road()});
    EXPECT_EQ(st.recentred_chains, 0);
    const auto lanes = road_lanes(m);
    ASSERT_EQ(lanes.size(), 4u);
    EXPECT_NEAR(lanes[0].y, 4.95, 0.05);
    EXPECT_NEAR(lanes[3].y, -4.95, 0.05);
}

TEST(Lanelet, InvalidConfigurationThrows) {
    Map m = empty_map();
    host::lanelet::LaneletConfig cfg;
    cfg.max_lane_width_m = 2.0;  // below the minimum lane width
    EXPECT_THROW(build_lanelets(m, std::vector<LaneletRoad>{}, cfg), host::hdmap::Error);
    cfg = {};
    cfg.station_step_m = 0;
    EXPECT_THROW(build_lanelets(m, std::vector<LaneletRoad>{}, cfg), host::hdmap::Error);
    cfg = {};
    cfg.recentre_max_m = 1e12;  // a station loop of 4e12 shifts
    EXPECT_THROW(build_lanelets(m, std::vector<LaneletRoad>{}, cfg), host::hdmap::Error);
    cfg = {};
    cfg.station_step_m = 1e-6;  // a million stations per metre
    EXPECT_THROW(build_lanelets(m, std::vector<LaneletRoad>{}, cfg), host::hdmap::Error);
    cfg = {};
    cfg.u_turn_min_deg = 400;
    EXPECT_THROW(build_lanelets(m, std::vector<LaneletRoad>{}, cfg), host::hdmap::Error);
}

}  // namespace
