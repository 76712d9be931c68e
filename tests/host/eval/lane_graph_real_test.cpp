// The lane-graph metrics on real ground truths (../shared/data) against themselves and edited copies.
#include <gtest/gtest.h>

#include <filesystem>

#include "host/eval/lane_graph.h"
#include "host/hdmap/io.h"

using namespace host::eval;
using host::hdmap::Lane;
using host::hdmap::Map;

namespace {

const std::string kData = std::string(SIO_SHARED_DIR) + "/data";
const std::string kPit =
    kData + "/hdmaps/argoverse2/log_map_archive_7fab2350-7eaf-3b7e-a39d-6937a4c1bede____PIT_city_47896.json";
const std::string kKarlsruhe = kData + "/hdmaps/lanelet2-karlsruhe/mapping_example.osm";
// The smallest aerial-lanes graph (7.1 km of lanes).
const std::string kAerial = kData + "/aerial-lanes/sat_29_lanes.json";

// The share of successor links whose lanes meet (end within the merge distance of the start): low when the
// derived centre lines ran the wrong way.
double joined_share(const Map& map, const LaneGraphOptions& o) {
    const auto centre = lane_centerlines(map);
    int64_t links = 0, joined = 0;
    for (size_t l = 0; l < map.lanes.size(); ++l)
        for (const int s : map.lanes[l].successors) {
            if (centre[l].empty() || centre[static_cast<size_t>(s)].empty()) continue;
            ++links;
            if ((centre[l].back() - centre[static_cast<size_t>(s)].front()).norm() <= o.joint_merge_m) ++joined;
        }
    return links > 0 ? static_cast<double>(joined) / static_cast<double>(links) : 0.0;
}

void expect_perfect(const LaneGraphMetrics& m) {
    EXPECT_DOUBLE_EQ(m.geo.precision, 1.0);
    EXPECT_DOUBLE_EQ(m.geo.recall, 1.0);
    EXPECT_DOUBLE_EQ(m.topo.precision, 1.0);
    EXPECT_DOUBLE_EQ(m.topo.recall, 1.0);
    EXPECT_DOUBLE_EQ(m.routing.connected_share(), 1.0);
}

// Every lane drawn backwards and every link turned round: the same nodes, the opposite routes.
Map reversed(Map map) {
    std::vector<std::vector<int>> preds(map.lanes.size());
    for (size_t l = 0; l < map.lanes.size(); ++l)
        for (const int s : map.lanes[l].successors) preds[static_cast<size_t>(s)].push_back(static_cast<int>(l));
    const auto centre = lane_centerlines(map);
    for (size_t l = 0; l < map.lanes.size(); ++l) {
        map.lanes[l].centerline_local.assign(centre[l].rbegin(), centre[l].rend());
        map.lanes[l].successors = preds[l];
    }
    return map;
}

}  // namespace

TEST(LaneGraphReal, ArgoversePittsburghAgainstItselfAndEditedCopies) {
    if (!std::filesystem::exists(kPit)) GTEST_SKIP() << "needs " << kPit << ": absent";
    const Map gt = host::hdmap::read_argoverse2(kPit);
    const LaneGraphOptions o;
    // AV2 stores no centre lines: they are the boundaries' mid-lines, and consecutive lanes must meet.
    EXPECT_GT(joined_share(gt, o), 0.99);
    const LaneGraphMetrics self = lane_graph_metrics(gt, gt, o);
    EXPECT_GT(self.ground_truth_nodes, 10000);
    EXPECT_GT(self.routing.ground_truth_pairs, 100);
    expect_perfect(self);

    // Every fifth lane dropped: precision stays ~1, recall falls to about the share of nodes kept.
    Map dropped = gt;
    std::vector<int> new_index(gt.lanes.size(), -1);
    dropped.lanes.clear();
    for (size_t l = 0; l < gt.lanes.size(); ++l)
        if (l % 5 != 0) {
            new_index[l] = static_cast<int>(dropped.lanes.size());
            dropped.lanes.push_back(gt.lanes[l]);
        }
    for (Lane& lane : dropped.lanes) {
        std::vector<int> kept;
        for (const int s : lane.successors)
            if (new_index[static_cast<size_t>(s)] >= 0) kept.push_back(new_index[static_cast<size_t>(s)]);
        lane.successors = kept;
    }
    const LaneGraphMetrics d = lane_graph_metrics(dropped, gt, o);
    EXPECT_GT(d.geo.precision, 0.99);
    const double kept_share = static_cast<double>(d.constructed_nodes) / static_cast<double>(d.ground_truth_nodes);
    EXPECT_NEAR(d.geo.recall, kept_share, 0.01);
    EXPECT_LT(d.geo.recall, 0.9);
    EXPECT_LT(d.topo.recall, d.geo.recall);
    EXPECT_LT(d.routing.connected_share(), 0.9);
    EXPECT_LT(d.routing.mapped_pairs, d.routing.checked_pairs);

    // Reversed: GEO and the reference's two-way TOPO cannot tell; routing can.
    const LaneGraphMetrics r = lane_graph_metrics(reversed(gt), gt, o);
    EXPECT_GT(r.geo.f1(), 0.999);
    EXPECT_GT(r.topo.f1(), 0.99);
    EXPECT_LT(r.routing.connected_share(), 0.1);
}

TEST(LaneGraphReal, Lanelet2KarlsruheAgainstItself) {
    if (!std::filesystem::exists(kKarlsruhe)) GTEST_SKIP() << "needs " << kKarlsruhe << ": absent";
    const Map gt = host::hdmap::read_lanelet2(kKarlsruhe);
    const LaneGraphOptions o;
    EXPECT_GT(joined_share(gt, o), 0.99);
    const LaneGraphMetrics self = lane_graph_metrics(gt, gt, o);
    EXPECT_GT(self.routing.ground_truth_lanes, 300);
    expect_perfect(self);
    // Shifted 2 m east, twice the radius: only nodes of other lanes that happen to lie within 1 m match.
    Map moved = gt;
    for (host::hdmap::Boundary& b : moved.boundaries)
        for (Eigen::Vector2d& p : b.points_local) p.x() += 2.0;
    const LaneGraphMetrics m = lane_graph_metrics(moved, gt, o);
    EXPECT_LT(m.geo.f1(), 0.5);
    EXPECT_LT(m.topo.f1(), m.geo.f1());
}

TEST(LaneGraphReal, AerialLanesTileAgainstItselfAndItsWaysOnly) {
    if (!std::filesystem::exists(kAerial)) GTEST_SKIP() << "needs " << kAerial << ": absent";
    const host::hdmap::AerialLanesTile tile = host::hdmap::read_aerial_lanes(kAerial);
    const Map gt = aerial_lane_graph_map(tile);
    double length_m = 0.0;
    for (const Lane& lane : gt.lanes) length_m += host::hdmap::polyline_length_m(lane.centerline_local);
    EXPECT_NEAR(length_m, tile.lane_graph_length_m, 0.01 * tile.lane_graph_length_m);
    const LaneGraphOptions o = LaneGraphOptions::from_pixels(tile.m_per_px);
    const LaneGraphMetrics self = lane_graph_metrics(gt, gt, o);
    EXPECT_GT(self.topo_seeds, 1000);
    expect_perfect(self);

    // The way chains of aerial_lanes_map (no links, no successors): every node of theirs is in the
    // ground truth, which also has the intersections.
    Map ways = host::hdmap::aerial_lanes_map(tile);
    const LaneGraphMetrics w = lane_graph_metrics(ways, gt, o);
    EXPECT_GT(w.geo.precision, 0.999);
    const double share = static_cast<double>(w.constructed_nodes) / static_cast<double>(w.ground_truth_nodes);
    EXPECT_NEAR(w.geo.recall, share, 0.005);
    EXPECT_LT(w.topo.recall, w.geo.recall);
    // Hardly a route: in these graphs links attach only at the ends of way chains, so a route from one
    // ground-truth lane to another leaves its way chain, and the chains have no successors. (Only a link
    // short enough to lie within the radius of one chain can share it.) Links have no counterpart.
    EXPECT_LT(w.routing.connected_share(), 0.01);
    EXPECT_LT(w.routing.mapped_lanes, self.routing.mapped_lanes / 2);
}
