// Lanelets rebuilt from real HD maps' painted lines and roads derived from their lane graphs (no OSM of these
// areas is in ../shared/data), scored against the maps' own lanes. Figures in docs/design/lanelet.md
// "Measured"; the floors below are those figures less a margin, so that a regression fails.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>

#include "host/hdmap/io.h"
#include "host/lanelet/lanelet.h"
#include "host/lanelet/score.h"
#include "host/world/lane_roads.h"

namespace {

using host::hdmap::Map;
using host::lanelet::LaneletRoad;

std::string hdmaps_dir() { return std::string(SIO_SHARED_DIR) + "/data/hdmaps"; }

// The map's roads as OSM would draw them (host/world roads_from_lane_graph: one way per cross-section run of
// the lane graph, ends reaching 8 m into the junctions); road ends closer than join_m are one junction node,
// placed at their mean. Widths by host/tiling's rule for a way with a lanes tag (lanes x 3.5 m).
std::vector<LaneletRoad> derived_roads(const Map& truth, double join_m = 12.0) {
    const auto roads = host::world::roads_from_lane_graph(host::world::lane_graph_of(truth));
    std::vector<Eigen::Vector2d> ends;
    for (const auto& r : roads) ends.push_back(r.centre_local.front()), ends.push_back(r.centre_local.back());
    std::vector<int> parent(ends.size());
    for (std::size_t i = 0; i < ends.size(); ++i) parent[i] = static_cast<int>(i);
    std::function<int(int)> find = [&](int x) {
        return parent[static_cast<std::size_t>(x)] == x
                   ? x
                   : parent[static_cast<std::size_t>(x)] = find(parent[static_cast<std::size_t>(x)]);
    };
    for (std::size_t i = 0; i < ends.size(); ++i)
        for (std::size_t j = i + 1; j < ends.size(); ++j)
            if ((ends[i] - ends[j]).norm() < join_m)
                parent[static_cast<std::size_t>(find(static_cast<int>(i)))] = find(static_cast<int>(j));
    std::map<int, std::pair<Eigen::Vector2d, int>> mean;
    for (std::size_t i = 0; i < ends.size(); ++i) {
        auto [it, fresh] = mean.try_emplace(find(static_cast<int>(i)), Eigen::Vector2d::Zero(), 0);
        it->second.first += ends[i];
        ++it->second.second;
    }
    std::vector<LaneletRoad> out;
    for (std::size_t r = 0; r < roads.size(); ++r) {
        LaneletRoad lr;
        lr.way_id = static_cast<std::int64_t>(r) + 1;
        lr.centre_local = roads[r].centre_local;
        const int a = find(static_cast<int>(2 * r)), b = find(static_cast<int>(2 * r + 1));
        const auto& ma = mean.at(a);
        const auto& mb = mean.at(b);
        if (ma.second > 1) lr.centre_local.front() = ma.first / ma.second;
        if (mb.second > 1) lr.centre_local.back() = mb.first / mb.second;
        lr.node_ids = {1 + a, a == b ? 1000000 + b : 1 + b};
        lr.oneway = roads[r].oneway ? host::osm::Oneway::kForward : host::osm::Oneway::kNo;
        lr.lanes = roads[r].lanes();
        if (!roads[r].oneway) lr.lanes_forward = roads[r].lanes_forward, lr.lanes_backward = roads[r].lanes_backward;
        lr.width_m = roads[r].lanes() * 3.5;
        out.push_back(std::move(lr));
    }
    return out;
}

host::lanelet::Score rebuild(const Map& truth, const std::vector<std::string>& kinds, const char* name) {
    Map built;
    built.crs = truth.crs;
    for (const auto& b : truth.boundaries)
        if (b.lane_class()) built.boundaries.push_back(b);
    const std::size_t painted = built.boundaries.size();
    const std::vector<LaneletRoad> roads = derived_roads(truth);
    const auto st = host::lanelet::build_lanelets(built, roads);
    host::lanelet::ScoreConfig sc;
    sc.kinds = kinds;
    const auto score = host::lanelet::score_lanelets(truth, built, sc);
    std::printf("%s: %zu painted lines, %zu derived roads -> %d road + %d junction lanelets\n  %s\n", name, painted,
                roads.size(), st.road_lanelets, st.junction_lanelets, host::lanelet::to_string(score).c_str());
    return score;
}

TEST(LaneletRealMaps, Karlsruhe) {
    const std::string path = hdmaps_dir() + "/lanelet2-karlsruhe/mapping_example.osm";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "needs " << path;
    const auto s = rebuild(host::hdmap::read_lanelet2(path), {"road"}, "Karlsruhe (Lanelet2)");
    EXPECT_GE(s.lane_share(), 0.50);
    EXPECT_GE(s.pair_share(), 0.55);
}

TEST(LaneletRealMaps, ArgoversePittsburgh) {
    const std::string path =
        hdmaps_dir() + "/argoverse2/log_map_archive_7fab2350-7eaf-3b7e-a39d-6937a4c1bede____PIT_city_47896.json";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "needs " << path;
    const auto s = rebuild(host::hdmap::read_argoverse2(path), {"VEHICLE", "BUS"}, "Pittsburgh (Argoverse 2)");
    EXPECT_GE(s.lane_share(), 0.65);
    EXPECT_GE(s.pair_share(), 0.70);
}

}  // namespace
