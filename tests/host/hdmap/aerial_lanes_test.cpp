// The aerial-lanes boundary derivation on hand-made graphs, and on a real tile.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>

#include "host/hdmap/aerial_lanes.h"
#include "host/hdmap/rasterize.h"
#include "test_util.h"

namespace hm = host::hdmap;
using BT = hm::BoundaryType;

namespace {

// Adds a straight directed lane from a to b as a chain of edges every 10 m.
void add_lane(hm::LaneGraph& g, Eigen::Vector2d a, Eigen::Vector2d b, bool link = false) {
    const int n = std::max(1, static_cast<int>((b - a).norm() / 10.0));
    const int first = static_cast<int>(g.nodes_m.size());
    for (int k = 0; k <= n; ++k) g.nodes_m.push_back(a + (b - a) * (static_cast<double>(k) / n));
    for (int k = 0; k < n; ++k) g.edges.push_back({first + k, first + k + 1, link});
}

struct Summary {
    std::map<BT, int> count;
    std::map<BT, double> length_m;
};
Summary summarize(const std::vector<hm::Boundary>& bs) {
    Summary s;
    for (const auto& b : bs) ++s.count[b.type], s.length_m[b.type] += b.length_m();
    return s;
}

// Every point of every boundary of this type has this y (a road along x).
void expect_at_y(const std::vector<hm::Boundary>& bs, BT type, std::vector<double> ys) {
    for (const auto& b : bs) {
        if (b.type != type) continue;
        const double y = b.points_local.front().y();
        bool known = false;
        for (double want : ys) known |= std::abs(y - want) < 1e-9;
        EXPECT_TRUE(known) << hm::to_string(type) << " at y=" << y;
        for (const auto& p : b.points_local) EXPECT_NEAR(p.y(), y, 1e-9);
    }
}

}  // namespace

TEST(AerialLanes, TwoLaneOneWayRoadGetsABrokenLineBetweenAndSolidEdges) {
    hm::LaneGraph g;
    add_lane(g, {0, 0}, {100, 0});
    add_lane(g, {0, 3.5}, {100, 3.5});
    const auto bs = hm::derive_boundaries(g);
    const Summary s = summarize(bs);
    EXPECT_EQ(s.count.at(BT::kWhiteBroken), 1);
    EXPECT_EQ(s.count.at(BT::kWhiteSolid), 2);
    EXPECT_EQ(s.count.count(BT::kDoubleYellow), 0u);
    EXPECT_NEAR(s.length_m.at(BT::kWhiteBroken), 100.0, 1e-9);
    expect_at_y(bs, BT::kWhiteBroken, {1.75});
    expect_at_y(bs, BT::kWhiteSolid, {-1.75, 5.25});
}

TEST(AerialLanes, OuterEdgesCanBeLeftOut) {
    hm::LaneGraph g;
    add_lane(g, {0, 0}, {100, 0});
    add_lane(g, {0, 3.5}, {100, 3.5});
    add_lane(g, {100, 7.0}, {0, 7.0});  // westbound beside them
    hm::BoundaryDerivation opt;
    opt.outer_edges = false;
    const auto bs = hm::derive_boundaries(g, opt);
    const Summary s = summarize(bs);
    EXPECT_EQ(s.count.count(BT::kWhiteSolid), 0u);
    EXPECT_EQ(s.count.at(BT::kWhiteBroken), 1);
    EXPECT_EQ(s.count.at(BT::kDoubleYellow), 1);
    expect_at_y(bs, BT::kWhiteBroken, {1.75});
    expect_at_y(bs, BT::kDoubleYellow, {5.25});
    EXPECT_EQ(summarize(hm::derive_boundaries(g)).count.at(BT::kWhiteSolid), 2);  // the default keeps them
}

TEST(AerialLanes, OnlyTheOuterEdgesAreWhatLeavingThemOutDrops) {
    // only_outer_edges emits exactly the runs that outer_edges = false drops: with a median gap where the
    // carriageways part (their own edges) and a lane that ends (an edge run that stops and restarts).
    hm::LaneGraph g;
    add_lane(g, {0, 0}, {100, 0});
    add_lane(g, {0, 3.5}, {60, 3.5});     // ends: from x = 60 the first lane's left side is an outer edge
    add_lane(g, {100, 7.0}, {0, 7.0});    // westbound: yellow beside the second lane; 7 m from the first one
    add_lane(g, {100, 14.0}, {0, 14.0});  // 7 m beyond: no neighbour (a median), so both get edges there
    hm::BoundaryDerivation only;
    only.only_outer_edges = true;
    hm::BoundaryDerivation none;
    none.outer_edges = false;
    const auto all = hm::derive_boundaries(g), edges = hm::derive_boundaries(g, only),
               rest = hm::derive_boundaries(g, none);
    ASSERT_FALSE(edges.empty());
    ASSERT_FALSE(rest.empty());
    for (const auto& b : edges) EXPECT_EQ(b.type, BT::kWhiteSolid);
    for (const auto& b : rest) EXPECT_NE(b.type, BT::kWhiteSolid);
    // Together they are the full derivation, point for point.
    std::vector<std::vector<Eigen::Vector2d>> want, got;
    for (const auto& b : all) want.push_back(b.points_local);
    for (const auto* part : {&edges, &rest})
        for (const auto& b : *part) got.push_back(b.points_local);
    const auto less = [](const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b) {
        if (a.front().x() != b.front().x()) return a.front().x() < b.front().x();
        if (a.front().y() != b.front().y()) return a.front().y() < b.front().y();
        return a.size() < b.size();
    };
    std::sort(want.begin(), want.end(), less);
    std::sort(got.begin(), got.end(), less);
    ASSERT_EQ(got.size(), want.size());
    for (size_t i = 0; i < want.size(); ++i) {
        ASSERT_EQ(got[i].size(), want[i].size()) << i;
        for (size_t k = 0; k < want[i].size(); ++k) EXPECT_LT((got[i][k] - want[i][k]).norm(), 1e-12);
    }
}

TEST(AerialLanes, TwoWayRoadGetsYellowBetweenOppositeDirections) {
    hm::LaneGraph g;
    add_lane(g, {0, 0}, {100, 0});      // eastbound
    add_lane(g, {100, 3.2}, {0, 3.2});  // westbound
    const auto bs = hm::derive_boundaries(g);
    const Summary s = summarize(bs);
    EXPECT_EQ(s.count.at(BT::kDoubleYellow), 1);
    EXPECT_EQ(s.count.at(BT::kWhiteSolid), 2);
    EXPECT_EQ(s.count.count(BT::kWhiteBroken), 0u);
    expect_at_y(bs, BT::kDoubleYellow, {1.6});
    expect_at_y(bs, BT::kWhiteSolid, {-1.75, 3.2 + 1.75});
}

TEST(AerialLanes, ThreeLanesTwoEastOneWest) {
    hm::LaneGraph g;
    add_lane(g, {0, -3.5}, {80, -3.5});
    add_lane(g, {0, 0}, {80, 0});
    add_lane(g, {80, 3.5}, {0, 3.5});
    const auto bs = hm::derive_boundaries(g);
    const Summary s = summarize(bs);
    EXPECT_EQ(s.count.at(BT::kWhiteBroken), 1);
    EXPECT_EQ(s.count.at(BT::kDoubleYellow), 1);
    EXPECT_EQ(s.count.at(BT::kWhiteSolid), 2);
    expect_at_y(bs, BT::kWhiteBroken, {-1.75});
    expect_at_y(bs, BT::kDoubleYellow, {1.75});
    expect_at_y(bs, BT::kWhiteSolid, {-5.25, 5.25});
}

TEST(AerialLanes, LanesTooFarApartAreSeparateRoadsAndLinksGiveNothing) {
    hm::LaneGraph g;
    add_lane(g, {0, 0}, {60, 0});
    add_lane(g, {60, 8.0}, {0, 8.0});  // across a median: no shared line
    // An intersection: turning links between the lane ends only.
    add_lane(g, {60, 0}, {75, 15}, /*link=*/true);
    add_lane(g, {75, -15}, {60, 8}, /*link=*/true);
    const auto bs = hm::derive_boundaries(g);
    const Summary s = summarize(bs);
    EXPECT_EQ(s.count.at(BT::kWhiteSolid), 4);
    EXPECT_EQ(s.count.size(), 1u);
    for (const auto& b : bs)
        for (const auto& p : b.points_local) EXPECT_LE(p.x(), 60.0 + 1e-9) << "a boundary inside the intersection";
    hm::LaneGraph links_only;
    add_lane(links_only, {0, 0}, {20, 20}, true);
    EXPECT_TRUE(hm::derive_boundaries(links_only).empty());
}

TEST(AerialLanes, CurvedParallelLanesFollowTheCurve) {
    hm::LaneGraph g;
    // Two concentric quarter circles (radius 30 and 33.5 m), same direction, as chains of 2 m edges.
    for (double r : {30.0, 33.5}) {
        const int first = static_cast<int>(g.nodes_m.size());
        for (int k = 0; k <= 40; ++k) {
            const double a = M_PI / 2 * k / 40;
            g.nodes_m.emplace_back(r * std::cos(a), r * std::sin(a));
        }
        for (int k = 0; k < 40; ++k) g.edges.push_back({first + k, first + k + 1, false});
    }
    const auto bs = hm::derive_boundaries(g);
    const Summary s = summarize(bs);
    ASSERT_EQ(s.count.at(BT::kWhiteBroken), 1);
    for (const auto& b : bs) {
        if (b.type != BT::kWhiteBroken) continue;
        for (const auto& p : b.points_local) EXPECT_NEAR(p.norm(), 31.75, 0.05);
    }
}

TEST(AerialLanes, RealTileDerivesAllThreeClasses) {
    const std::string path = std::string(SIO_SHARED_DIR) + "/data/aerial-lanes/sat_1_lanes.json";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "needs ../shared/data/aerial-lanes: absent";
    const hm::AerialLanesTile tile = hm::read_aerial_lanes(path);
    EXPECT_EQ(tile.width_px, 4096);
    EXPECT_EQ(tile.graph.edges.size(), 1086u);
    // The graph's total edge length is the source's lane_graph_length_m.
    double len_m = 0.0;
    for (const auto& e : tile.graph.edges)
        len_m +=
            (tile.graph.nodes_m[static_cast<std::size_t>(e.to)] - tile.graph.nodes_m[static_cast<std::size_t>(e.from)])
                .norm();
    EXPECT_NEAR(len_m, tile.lane_graph_length_m, 1.0);
    const hm::Map map = hm::aerial_lanes_map(tile);
    const Summary s = summarize(map.boundaries);
    for (const auto& [t, n] : s.count)
        std::printf("  %s: %d boundaries, %.0f m\n", std::string(hm::to_string(t)).c_str(), n, s.length_m.at(t));
    EXPECT_GT(s.length_m.at(BT::kWhiteBroken), 200.0);
    EXPECT_GT(s.length_m.at(BT::kDoubleYellow), 200.0);
    EXPECT_GT(s.length_m.at(BT::kWhiteSolid), 1000.0);
    // Labels of the whole image at its own 0.125 m/px: pixel-exact with the JPEG, all inside it.
    host::geo::TileGeometry full = hm::aerial_tile_geometry(tile, 2048, 2048, 4096, 0.125);
    const cv::Mat img = hm::rasterize_lanes(map, full);
    EXPECT_GT(cv::countNonZero(img.reshape(1)), 10000);
    EXPECT_NEAR(map.crs.origin.lat_deg, 42.312408 + 256.0 / 111111.0, 1e-9);
}

TEST(AerialLanes, NodesLieOnTheImageOnceTheAnnotationMarginIsRemoved) {
    // The source annotates on a canvas 128 px wider than the image on each side; its nodes span ~[124, 4226]
    // in canvas pixels. In image pixels every node of every real tile must lie on (or just at) the image.
    const std::string dir = std::string(SIO_SHARED_DIR) + "/data/aerial-lanes";
    if (!std::filesystem::exists(dir + "/sat_1_lanes.json"))
        GTEST_SKIP() << "needs ../shared/data/aerial-lanes: absent";
    for (const char* name : {"sat_1", "sat_7", "sat_13", "sat_20"}) {
        const hm::AerialLanesTile tile = hm::read_aerial_lanes(dir + "/" + name + "_lanes.json");
        double lo = 1e9, hi = -1e9;
        for (const Eigen::Vector2d& p : tile.graph.nodes_m) {
            const Eigen::Vector2d px(p.x() / tile.m_per_px + 0.5 * tile.width_px,
                                     0.5 * tile.height_px - p.y() / tile.m_per_px);
            lo = std::min({lo, px.x(), px.y()}), hi = std::max({hi, px.x(), px.y()});
        }
        EXPECT_GT(lo, -60.0) << name;
        EXPECT_LT(hi, tile.width_px + 60.0) << name;
        EXPECT_LT(lo, 10.0) << name;  // lanes run to the image's edges
    }
}

TEST(AerialLanes, MarginKeyOverridesTheSourceDefault) {
    const std::string path = hdmap_test::temp_path("margin_lanes.json");
    std::ofstream(path) << R"({"meters_per_pixel": 0.125, "image_size_px": [4096, 4096], "corner_lat_lon": [1, 2],
        "annotation_margin_px": 0, "lane_graph": {"nodes_px": [[2048, 2048], [2056, 2048]], "directed_edges": [[0, 1, "way"]]}})";
    const hm::AerialLanesTile zero = hm::read_aerial_lanes(path);
    EXPECT_NEAR(zero.graph.nodes_m[0].norm(), 0.0, 1e-12);
    std::ofstream(path) << R"({"meters_per_pixel": 0.125, "image_size_px": [4096, 4096], "corner_lat_lon": [1, 2],
        "lane_graph": {"nodes_px": [[2176, 2176], [2184, 2176]], "directed_edges": [[0, 1, "way"]]}})";
    const hm::AerialLanesTile dflt = hm::read_aerial_lanes(path);
    EXPECT_NEAR(dflt.graph.nodes_m[0].norm(), 0.0, 1e-12);  // canvas (2176, 2176) = image centre
    EXPECT_NEAR(dflt.graph.nodes_m[1].x(), 1.0, 1e-12);
    std::filesystem::remove(path);
}

TEST(AerialLanes, BadFileThrowsNamingIt) {
    const std::string path = hdmap_test::temp_path("bad_lanes.json");
    std::ofstream(path) << R"({"meters_per_pixel": 0.125, "image_size_px": [4096, 4096], "corner_lat_lon": [1, 2],
        "lane_graph": {"nodes_px": [[0, 0]], "directed_edges": [[0, 5, "way"]]}})";
    try {
        hm::read_aerial_lanes(path);
        FAIL() << "no error";
    } catch (const hm::Error& e) { EXPECT_NE(std::string(e.what()).find(path), std::string::npos); }
    std::filesystem::remove(path);
}
