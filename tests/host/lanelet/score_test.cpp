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

}  // namespace
