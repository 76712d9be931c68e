// The scoring itself: a map scores full marks against itself, nothing once moved 1.5 m sideways, and a dropped
// successor shows in the pairs and routes.
#include <gtest/gtest.h>

#include "host/lanelet/lanelet.h"
#include "host/lanelet/score.h"
#include "lanelet_fixtures.h"

namespace {

using namespace lanelet_test;
using host::hdmap::Map;

Map two_pieces() {
    Map m = empty_map();
    for (double y : {3.3, 0.0, -3.3})
        add_line(m, straight({-100, y}, {100, y}), y == 0 ? BoundaryType::kDoubleYellow : BoundaryType::kWhiteSolid);
    auto r = road(7, straight({-100, 0}, {100, 0}, 50), {1, 2, 3, 4, 5}, host::osm::Oneway::kNo, 2, 6.6);
    host::lanelet::build_lanelets(m, std::vector<host::lanelet::LaneletRoad>{r});
    return m;
}

TEST(LaneletScore, AMapAgainstItselfScoresFullMarks) {
    const Map m = two_pieces();
    const auto s = host::lanelet::score_lanelets(m, m);
    EXPECT_EQ(s.matched_lanes, s.true_lanes);
    EXPECT_EQ(s.pairs_found, s.true_pairs);
    EXPECT_GT(s.true_pairs, 0);  // the dead-end U-turns link the two directions
    EXPECT_EQ(s.routes_found, s.routes);
    EXPECT_EQ(s.built_matched, s.built_lanes);
}

TEST(LaneletScore, LanesMovedSidewaysOrUnlinkedAreMisses) {
    const Map truth = two_pieces();
    Map moved = truth;
    for (auto& l : moved.lanes)
        for (auto& p : l.centerline_local) p.y() += 1.5;
    EXPECT_EQ(host::lanelet::score_lanelets(truth, moved).matched_lanes, 0);
    Map unlinked = truth;
    for (auto& l : unlinked.lanes) l.successors.clear();
    const auto s = host::lanelet::score_lanelets(truth, unlinked);
    EXPECT_EQ(s.matched_lanes, s.true_lanes);
    EXPECT_EQ(s.pairs_found, 0);
    EXPECT_EQ(s.routes_found, 0);
}

// Routes start at max_route_sources evenly spaced true lanes; with the cap at the lane count, they are all of them.
TEST(LaneletScore, RoutesStartAtEvenlySpacedLanesWhenCapped) {
    const Map m = two_pieces();
    host::lanelet::ScoreConfig all;
    all.max_route_sources = 0;
    const auto full = host::lanelet::score_lanelets(m, m, all);
    ASSERT_GE(full.true_lanes, 4);
    EXPECT_EQ(full.route_sources, full.true_lanes);
    host::lanelet::ScoreConfig at_count = all;
    at_count.max_route_sources = full.true_lanes;
    EXPECT_EQ(host::lanelet::score_lanelets(m, m, at_count).routes, full.routes);
    host::lanelet::ScoreConfig two = all;
    two.max_route_sources = 2;
    const auto capped = host::lanelet::score_lanelets(m, m, two);
    EXPECT_EQ(capped.route_sources, 2);
    EXPECT_GT(capped.routes, 0);
    EXPECT_LT(capped.routes, full.routes);
    EXPECT_EQ(capped.routes_found, capped.routes);
    // Lanes 0 and n/2 (the two evenly spaced ones): their routes counted by hand from the truth's reachability.
    long long expected = 0;
    for (const int a : {0, full.true_lanes / 2}) {
        const std::vector<bool> r = host::lanelet::reachable(m, a);
        for (std::size_t b = 0; b < r.size(); ++b) expected += r[b] && static_cast<int>(b) != a;
    }
    EXPECT_EQ(capped.routes, expected);
}

}  // namespace
