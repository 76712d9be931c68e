// Junctions: T and X junctions of roads with known lanes give the expected successor pairs through junction
// lanelets that share the arms' end points; turn:lanes restrict them; a dead end gets a U-turn, a road cut where
// the data ends does not.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "host/lanelet/lanelet.h"
#include "lanelet_fixtures.h"

namespace {

using namespace lanelet_test;
using host::hdmap::Map;
using host::lanelet::build_lanelets;
using host::lanelet::LaneletRoad;
using host::osm::Oneway;

// Paint of a two-way road along the unit direction u from a to b: edges solid, centre double yellow, lanes of
// 3.3 m, n lanes each way; the lines stop `trim` short of both ends.
void paint_road(Map& m, Eigen::Vector2d a, Eigen::Vector2d b, int n, double trim_a, double trim_b) {
    const Eigen::Vector2d u = (b - a).normalized(), nl(-u.y(), u.x());
    a += trim_a * u, b -= trim_b * u;
    for (int k = -n; k <= n; ++k) {
        const BoundaryType t = k == 0             ? BoundaryType::kDoubleYellow
                               : std::abs(k) == n ? BoundaryType::kWhiteSolid
                                                  : BoundaryType::kWhiteBroken;
        add_line(m, straight(a + 3.3 * k * nl, b + 3.3 * k * nl, 2.0), t);
    }
}

LaneletRoad two_way(std::int64_t way, Line pts, std::vector<std::int64_t> nodes, int n) {
    LaneletRoad r = road(way, std::move(pts), std::move(nodes), Oneway::kNo, 2 * n, 6.6 * n);
    r.lanes_forward = r.lanes_backward = n;
    return r;
}

// The road lanelet (not a junction one) whose centre line passes within 0.6 m of p, running along dir.
int lane_at(const Map& m, const Eigen::Vector2d& p, const Eigen::Vector2d& dir) {
    for (std::size_t l = 0; l < m.lanes.size(); ++l) {
        if (m.lanes[l].is_intersection) continue;
        const auto c = host::lanelet::lane_centerline(m, m.lanes[l]);
        for (std::size_t i = 1; i < c.size(); ++i) {
            const Eigen::Vector2d e = c[i] - c[i - 1];
            const double t = std::clamp((p - c[i - 1]).dot(e) / e.squaredNorm(), 0.0, 1.0);
            if ((c[i - 1] + t * e - p).norm() < 0.6 && e.normalized().dot(dir) > 0.9) return static_cast<int>(l);
        }
    }
    return -1;
}

// A lane side's first or last point in the lane's driving direction (a line shared with the opposite
// direction runs one way only).
Eigen::Vector2d side_end(const Map& m, const host::hdmap::Lane& lane, bool left, bool at_end) {
    const auto& pts = m.boundaries[static_cast<std::size_t>((left ? lane.left : lane.right).at(0))].points_local;
    const auto c = host::lanelet::lane_centerline(m, lane);
    const bool along = (pts.front() - c.front()).norm() < (pts.back() - c.front()).norm();
    return along == at_end ? pts.back() : pts.front();
}

// (from, to) of every road-lane pair joined through one junction lanelet; checks that the junction lanelet's
// sides start at the from-lane's ends and end at the to-lane's starts exactly.
std::set<std::pair<int, int>> pairs_through_junctions(const Map& m) {
    std::set<std::pair<int, int>> out;
    for (std::size_t a = 0; a < m.lanes.size(); ++a) {
        if (m.lanes[a].is_intersection) continue;
        for (int j : m.lanes[a].successors) {
            const auto& J = m.lanes[static_cast<std::size_t>(j)];
            if (!J.is_intersection) continue;
            for (int b : J.successors) {
                out.insert({static_cast<int>(a), b});
                const auto& A = m.lanes[a];
                const auto& B = m.lanes[static_cast<std::size_t>(b)];
                for (bool left : {true, false}) {
                    EXPECT_EQ(side_end(m, J, left, false), side_end(m, A, left, true));
                    EXPECT_EQ(side_end(m, J, left, true), side_end(m, B, left, false));
                }
            }
        }
    }
    return out;
}

host::lanelet::LaneletConfig no_u_turns() {
    host::lanelet::LaneletConfig cfg;
    cfg.dead_end_u_turns = false;  // the far ends of the arms are dead ends
    return cfg;
}

const Eigen::Vector2d E(1, 0), W(-1, 0), N(0, 1), S(0, -1);

TEST(Junction, TJunctionConnectsEveryArmToTheOthers) {
    // Main road west-east through node 2 at the origin, side road south from node 2; one lane each way.
    Map m = empty_map();
    paint_road(m, {-150, 0}, {0, 0}, 1, 0, 10);
    paint_road(m, {0, 0}, {150, 0}, 1, 10, 0);
    paint_road(m, {0, 0}, {0, -150}, 1, 10, 0);
    add_line(m, straight({-10, 3.3}, {10, 3.3}, 2.0), BoundaryType::kWhiteSolid);  // the north edge runs on
    const std::vector<LaneletRoad> roads{two_way(10, {{-150, 0}, {0, 0}, {150, 0}}, {1, 2, 3}, 1),
                                         two_way(11, {{0, 0}, {0, -150}}, {2, 4}, 1)};
    const auto st = build_lanelets(m, roads, no_u_turns());
    const int west_in = lane_at(m, {-20, -1.65}, E), west_out = lane_at(m, {-20, 1.65}, W);
    const int east_in = lane_at(m, {20, 1.65}, W), east_out = lane_at(m, {20, -1.65}, E);
    const int south_in = lane_at(m, {1.65, -20}, N), south_out = lane_at(m, {-1.65, -20}, S);
    for (int l : {west_in, west_out, east_in, east_out, south_in, south_out}) ASSERT_GE(l, 0);
    const std::set<std::pair<int, int>> expected{{west_in, east_out},  {west_in, south_out}, {east_in, west_out},
                                                 {east_in, south_out}, {south_in, west_out}, {south_in, east_out}};
    EXPECT_EQ(pairs_through_junctions(m), expected);
    EXPECT_EQ(st.junction_lanelets - st.u_turns, 6);
    // The lanes stop where the paint stops, not where the north edge line does.
    const auto c = host::lanelet::lane_centerline(m, m.lanes[static_cast<std::size_t>(west_in)]);
    EXPECT_NEAR(c.back().x(), -10, 1.01);
}

// The T junction of the first test, with the west arm's paint as the network draws it near a junction: both edge
// lines bend outward round the kerbs' corners over their last 4 m, 1 m off at their ends, 1 m past the centre line's.
Map t_junction_with_bent_edges(const host::lanelet::LaneletConfig& cfg, int* west_in) {
    Map m = empty_map();
    add_line(m, straight({-150, 0}, {-10, 0}, 2.0), BoundaryType::kDoubleYellow);
    for (const double side : {-1.0, 1.0}) {
        Line edge = straight({-150, 3.3 * side}, {-13, 3.3 * side}, 2.0);
        for (double x = -12.5; x <= -9.0; x += 0.5) edge.push_back({x, side * (3.3 + (x + 13) * (x + 13) / 16)});
        add_line(m, edge, BoundaryType::kWhiteSolid);
    }
    paint_road(m, {0, 0}, {150, 0}, 1, 10, 0);
    paint_road(m, {0, 0}, {0, -150}, 1, 10, 0);
    const std::vector<LaneletRoad> roads{two_way(10, {{-150, 0}, {0, 0}, {150, 0}}, {1, 2, 3}, 1),
                                         two_way(11, {{0, 0}, {0, -150}}, {2, 4}, 1)};
    build_lanelets(m, roads, cfg);
    *west_in = lane_at(m, {-20, -1.65}, E);
    return m;
}

TEST(Junction, AnEdgeLineBendingRoundTheCornerDoesNotPullTheLaneAlong) {
    host::lanelet::LaneletConfig cfg = no_u_turns();
    int lane = -1;
    const Map m = t_junction_with_bent_edges(cfg, &lane);
    ASSERT_GE(lane, 0);
    // The bend is cut where it leaves the line's course by more than junction_tail_dev_m (0.6 m): the lane ends
    // with the centre line's paint, its right side at most that far off its course.
    const auto c = host::lanelet::lane_centerline(m, m.lanes[static_cast<std::size_t>(lane)]);
    EXPECT_NEAR(c.back().x(), -10, 0.51);
    const Eigen::Vector2d right = side_end(m, m.lanes[static_cast<std::size_t>(lane)], false, true);
    EXPECT_GT(right.y(), -3.3 - cfg.junction_tail_dev_m - 0.01);
    // Without the rule the lane runs on with the bent edges, its side the whole metre off.
    cfg.junction_tail_dev_m = 0.0;
    const Map bent = t_junction_with_bent_edges(cfg, &lane);
    ASSERT_GE(lane, 0);
    const auto cb = host::lanelet::lane_centerline(bent, bent.lanes[static_cast<std::size_t>(lane)]);
    EXPECT_GT(cb.back().x(), -9.5);
    EXPECT_LT(side_end(bent, bent.lanes[static_cast<std::size_t>(lane)], false, true).y(), -4.0);
}

TEST(Junction, XJunctionConnectsLaneByLaneStraightAndTurnsFromTheOuterLanes) {
    // A 2 + 2 main road west-east crossing a 1 + 1 road south-north at node 2.
    Map m = empty_map();
    paint_road(m, {-150, 0}, {0, 0}, 2, 0, 12);
    paint_road(m, {0, 0}, {150, 0}, 2, 12, 0);
    paint_road(m, {0, -150}, {0, 0}, 1, 0, 12);
    paint_road(m, {0, 0}, {0, 150}, 1, 12, 0);
    const std::vector<LaneletRoad> roads{two_way(10, {{-150, 0}, {0, 0}, {150, 0}}, {1, 2, 3}, 2),
                                         two_way(11, {{0, -150}, {0, 0}, {0, 150}}, {4, 2, 5}, 1)};
    build_lanelets(m, roads, no_u_turns());
    const int wi_in = lane_at(m, {-20, -1.65}, E), wi_out = lane_at(m, {-20, -4.95}, E);  // westen arm, inner/outer
    const int ei_in = lane_at(m, {20, 1.65}, W), eo_in = lane_at(m, {20, 4.95}, W);
    const int e_in_out = lane_at(m, {20, -1.65}, E), e_outer_out = lane_at(m, {20, -4.95}, E);
    const int w_in_out = lane_at(m, {-20, 1.65}, W), w_outer_out = lane_at(m, {-20, 4.95}, W);
    const int s_in = lane_at(m, {1.65, -20}, N), s_out = lane_at(m, {-1.65, -20}, S);
    const int n_in = lane_at(m, {-1.65, 20}, S), n_out = lane_at(m, {1.65, 20}, N);
    for (int l : {wi_in, wi_out, ei_in, eo_in, e_in_out, e_outer_out, w_in_out, w_outer_out, s_in, s_out, n_in, n_out})
        ASSERT_GE(l, 0);
    const std::set<std::pair<int, int>> expected{
        // from the west: through lane by lane, left (north) from the inner lane, right (south) from the outer
        {wi_in, e_in_out},
        {wi_out, e_outer_out},
        {wi_in, n_out},
        {wi_out, s_out},
        // from the east
        {ei_in, w_in_out},
        {eo_in, w_outer_out},
        {ei_in, s_out},
        {eo_in, n_out},
        // from the south: through, left into the west arm's inner lane, right into the east arm's outer lane
        {s_in, n_out},
        {s_in, w_in_out},
        {s_in, e_outer_out},
        // from the north
        {n_in, s_out},
        {n_in, e_in_out},
        {n_in, w_outer_out}};
    EXPECT_EQ(pairs_through_junctions(m), expected);
}

TEST(Junction, TurnLanesDecideWhichLaneTurns) {
    // The west arm's two eastbound lanes are tagged "left;through|right": the inner one turns left and goes on,
    // the outer one only turns right. The west way ends at the junction node, so its turn:lanes apply there.
    Map m = empty_map();
    paint_road(m, {-150, 0}, {0, 0}, 2, 0, 12);
    paint_road(m, {0, 0}, {150, 0}, 2, 12, 0);
    paint_road(m, {0, -150}, {0, 0}, 1, 0, 12);
    paint_road(m, {0, 0}, {0, 150}, 1, 12, 0);
    LaneletRoad west = two_way(10, {{-150, 0}, {0, 0}}, {1, 2}, 2);
    west.turn_lanes_forward = "left;through|right";
    const std::vector<LaneletRoad> roads{west, two_way(12, {{0, 0}, {150, 0}}, {2, 3}, 2),
                                         two_way(11, {{0, -150}, {0, 0}, {0, 150}}, {4, 2, 5}, 1)};
    build_lanelets(m, roads, no_u_turns());
    const int wi = lane_at(m, {-20, -1.65}, E), wo = lane_at(m, {-20, -4.95}, E);
    const int e_in = lane_at(m, {20, -1.65}, E), e_out = lane_at(m, {20, -4.95}, E);
    const int s_out = lane_at(m, {-1.65, -20}, S), n_out = lane_at(m, {1.65, 20}, N);
    std::set<std::pair<int, int>> from_west;
    for (const auto& p : pairs_through_junctions(m))
        if (p.first == wi || p.first == wo) from_west.insert(p);
    // Through from the one through lane: it takes the inner lane and the outer one beyond it.
    const std::set<std::pair<int, int>> expected{{wi, n_out}, {wi, e_in}, {wi, e_out}, {wo, s_out}};
    EXPECT_EQ(from_west, expected);
}

TEST(Junction, DeadEndGetsAUTurnSharingTheLaneEnds) {
    Map m = empty_map();
    paint_road(m, {0, 0}, {100, 0}, 1, 0, 0);
    const std::vector<LaneletRoad> roads{two_way(10, {{0, 0}, {100, 0}}, {1, 2}, 1)};
    const auto st = build_lanelets(m, roads);
    EXPECT_EQ(st.u_turns, 2);
    const int east = lane_at(m, {50, -1.65}, E), west = lane_at(m, {50, 1.65}, W);
    ASSERT_GE(east, 0);
    ASSERT_GE(west, 0);
    EXPECT_TRUE(host::lanelet::reachable(m, east)[static_cast<std::size_t>(west)]);
    EXPECT_TRUE(host::lanelet::reachable(m, west)[static_cast<std::size_t>(east)]);
}

TEST(Junction, NoUTurnWhereTheDataEnds) {
    // The same road with the imagery (data_box) ending 5 m past its east end: that end is where the ways were cut,
    // the west end (50 m inside the box) is still a dead end.
    Map m = empty_map();
    paint_road(m, {0, 0}, {100, 0}, 1, 0, 0);
    const std::vector<LaneletRoad> roads{two_way(10, {{0, 0}, {100, 0}}, {1, 2}, 1)};
    host::lanelet::LaneletConfig cfg;
    cfg.data_box = std::array<Eigen::Vector2d, 2>{Eigen::Vector2d(-50, -50), Eigen::Vector2d(105, 50)};
    const auto st = build_lanelets(m, roads, cfg);
    EXPECT_EQ(st.u_turns, 1);
    EXPECT_EQ(st.data_edge_ends, 1);
    const int east = lane_at(m, {50, -1.65}, E), west = lane_at(m, {50, 1.65}, W);
    ASSERT_GE(east, 0);
    ASSERT_GE(west, 0);
    EXPECT_FALSE(host::lanelet::reachable(m, east)[static_cast<std::size_t>(west)]) << "no U-turn at the cut end";
    EXPECT_TRUE(host::lanelet::reachable(m, west)[static_cast<std::size_t>(east)]) << "the west dead end turns";
    // A box whose margin is 0 keeps both.
    Map m2 = empty_map();
    paint_road(m2, {0, 0}, {100, 0}, 1, 0, 0);
    cfg.data_edge_margin_m = 0;
    EXPECT_EQ(build_lanelets(m2, roads, cfg).u_turns, 2);
}

TEST(Junction, WaysLeavingTheImageryAreCutAtItsEdge) {
    // A road from x = -150 to 150 painted all along, the imagery (data_box) from x = -60 to 60, and a side road
    // wholly outside it: lanelets reach clip_margin_m (10 m) beyond the box and no farther, none is made on the
    // outside road, the cut ends get no U-turn; without the clip the lanelets run the whole way.
    const std::vector<LaneletRoad> roads{two_way(10, {{-150, 0}, {0, 0}, {150, 0}}, {1, 2, 3}, 1),
                                         two_way(11, {{120, 0}, {120, -100}}, {3, 4}, 1)};
    auto build = [&](bool clip, host::lanelet::LaneletStats* st) {
        Map m = empty_map();
        paint_road(m, {-150, 0}, {150, 0}, 1, 0, 0);
        host::lanelet::LaneletConfig cfg;
        cfg.data_box = std::array<Eigen::Vector2d, 2>{Eigen::Vector2d(-60, -50), Eigen::Vector2d(60, 50)};
        cfg.clip_to_data_box = clip;
        *st = build_lanelets(m, roads, cfg);
        double reach = 0;
        for (const auto& lane : m.lanes)
            for (const auto& p : host::lanelet::lane_centerline(m, lane)) reach = std::max(reach, std::abs(p.x()));
        return std::pair{m, reach};
    };
    host::lanelet::LaneletStats st;
    const auto [m, reach] = build(true, &st);
    EXPECT_NEAR(reach, 70, 0.01);
    EXPECT_EQ(st.u_turns, 0);
    EXPECT_EQ(st.data_edge_ends, 2);
    const int east = lane_at(m, {0, -1.65}, E), west = lane_at(m, {0, 1.65}, W);
    EXPECT_GE(east, 0);
    EXPECT_GE(west, 0);
    const auto [whole, whole_reach] = build(false, &st);
    EXPECT_GT(whole_reach, 149);
    EXPECT_GE(lane_at(whole, {118.35, -50}, S), 0) << "the side road's lanelets, when not clipped";
}

TEST(Junction, RoadsChainThroughADegreeTwoNodeWithoutAJunction) {
    // Two ways meeting end to end in line (a tag change): one road, its lanes continue without junction lanelets.
    Map m = empty_map();
    paint_road(m, {-100, 0}, {100, 0}, 1, 0, 0);
    const std::vector<LaneletRoad> roads{two_way(10, {{-100, 0}, {0, 0}}, {1, 2}, 1),
                                         two_way(11, {{0, 0}, {100, 0}}, {2, 3}, 1)};
    const auto st = build_lanelets(m, roads);
    EXPECT_EQ(st.chains, 1);
    EXPECT_EQ(st.junction_lanelets - st.u_turns, 0);
    EXPECT_EQ(st.road_lanelets, 2);
}

TEST(Junction, OneWayMeetingTwoWayInLineIsAJunction) {
    // A one-way road of two westbound lanes meets a 1 + 1 road end to end at node 2: a divided road's end. Both
    // one-way lanes go on into the westbound lane; nothing enters the one-way road.
    Map m = empty_map();
    paint_road(m, {-150, 0}, {0, 0}, 1, 0, 10);
    for (double y : {3.3, 0.0, -3.3})
        add_line(m, straight({10, y}, {150, y}, 2.0), y == 0 ? BoundaryType::kWhiteBroken : BoundaryType::kWhiteSolid);
    LaneletRoad one_way = road(12, {{150, 0}, {0, 0}}, {3, 2}, Oneway::kForward, 2, 6.6);  // drawn westwards
    const std::vector<LaneletRoad> roads{two_way(10, {{-150, 0}, {0, 0}}, {1, 2}, 1), one_way};
    const auto st = build_lanelets(m, roads, no_u_turns());
    EXPECT_EQ(st.chains, 2);
    const int north = lane_at(m, {20, 1.65}, W), south = lane_at(m, {20, -1.65}, W), out = lane_at(m, {-20, 1.65}, W);
    ASSERT_GE(north, 0);
    ASSERT_GE(south, 0);
    ASSERT_GE(out, 0);
    const std::set<std::pair<int, int>> expected{{north, out}, {south, out}};
    EXPECT_EQ(pairs_through_junctions(m), expected);
}

}  // namespace
