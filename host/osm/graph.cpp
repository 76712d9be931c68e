// The road graph: ways split at junctions (nodes shared by roads) into edges.
#include "host/osm/osm.h"

#include <algorithm>
#include <unordered_map>

namespace host::osm {

std::optional<std::size_t> RoadGraph::find_vertex(std::int64_t node_id) const {
    const auto it = std::lower_bound(vertices.begin(), vertices.end(), node_id,
                                     [](const Vertex& v, std::int64_t id) { return v.node_id < id; });
    if (it == vertices.end() || it->node_id != node_id) return std::nullopt;
    return static_cast<std::size_t>(it - vertices.begin());
}

RoadGraph build_road_graph(std::vector<Road> roads) {
    RoadGraph g;
    g.roads = std::move(roads);

    // A node is a vertex when it ends a road or occurs more than once over all roads (shared or a loop).
    std::unordered_map<std::int64_t, int> uses;
    for (const Road& r : g.roads) {
        for (const std::int64_t id : r.node_ids) ++uses[id];
    }
    auto is_vertex = [&](const Road& r, std::size_t i) {
        return i == 0 || i + 1 == r.node_ids.size() || uses.at(r.node_ids[i]) > 1;
    };
    std::unordered_map<std::int64_t, geo::LatLon> vertex_pos;
    for (const Road& r : g.roads) {
        for (std::size_t i = 0; i < r.node_ids.size(); ++i) {
            if (is_vertex(r, i)) vertex_pos.emplace(r.node_ids[i], r.geometry[i]);
        }
    }
    g.vertices.reserve(vertex_pos.size());
    for (const auto& [id, pos] : vertex_pos) g.vertices.push_back({id, pos, 0});
    std::sort(g.vertices.begin(), g.vertices.end(),
              [](const Vertex& a, const Vertex& b) { return a.node_id < b.node_id; });

    for (std::size_t ri = 0; ri < g.roads.size(); ++ri) {
        const Road& r = g.roads[ri];
        if (r.node_ids.size() < 2) continue;
        std::size_t start = 0;
        for (std::size_t i = 1; i < r.node_ids.size(); ++i) {
            if (!is_vertex(r, i)) continue;
            Edge e;
            e.road = ri;
            e.from = *g.find_vertex(r.node_ids[start]);
            e.to = *g.find_vertex(r.node_ids[i]);
            e.node_ids.assign(r.node_ids.begin() + static_cast<std::ptrdiff_t>(start),
                              r.node_ids.begin() + static_cast<std::ptrdiff_t>(i) + 1);
            e.geometry.assign(r.geometry.begin() + static_cast<std::ptrdiff_t>(start),
                              r.geometry.begin() + static_cast<std::ptrdiff_t>(i) + 1);
            ++g.vertices[e.from].degree;
            ++g.vertices[e.to].degree;
            g.edges.push_back(std::move(e));
            start = i;
        }
    }
    return g;
}

}  // namespace host::osm
