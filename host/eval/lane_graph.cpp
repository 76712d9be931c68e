// Lane maps -> graphs of centre-line nodes, and the lane-graph metrics' entry point (docs/METRICS.md
// "Lane-graph metrics").
#include "host/eval/lane_graph.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "host/eval/detail.h"
#include "host/eval/error.h"
#include "host/eval/lane_graph_detail.h"

namespace host::eval {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Spacing of the mid-line's samples: fine enough that a 20 m curve radius deviates < 2 mm from its chord.
constexpr double kMidLineStepM = 0.5;

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

std::vector<Eigen::Vector2d> without_repeats(const std::vector<Eigen::Vector2d>& pts) {
    std::vector<Eigen::Vector2d> out;
    for (const Eigen::Vector2d& p : pts)
        if (out.empty() || p != out.back()) out.push_back(p);
    return out;
}

// Points at the given increasing arc positions of a polyline without repeats (arc = its arc lengths).
std::vector<Eigen::Vector2d> points_at(const std::vector<Eigen::Vector2d>& pts, const std::vector<double>& arc,
                                       const std::vector<double>& positions) {
    std::vector<Eigen::Vector2d> out;
    out.reserve(positions.size());
    size_t seg = 1;
    for (const double s : positions) {
        while (seg + 1 < pts.size() && arc[seg] < s) ++seg;
        const double t = std::clamp((s - arc[seg - 1]) / (arc[seg] - arc[seg - 1]), 0.0, 1.0);
        out.push_back(pts[seg - 1] + t * (pts[seg] - pts[seg - 1]));
    }
    return out;
}

// n points at arc fractions k / (n - 1), both ends exact.
std::vector<Eigen::Vector2d> resample_fractions(const std::vector<Eigen::Vector2d>& pts, size_t n) {
    const std::vector<double> arc = detail::arc_lengths(pts);
    std::vector<double> positions(n);
    for (size_t k = 0; k < n; ++k) positions[k] = arc.back() * static_cast<double>(k) / static_cast<double>(n - 1);
    std::vector<Eigen::Vector2d> out = points_at(pts, arc, positions);
    out.front() = pts.front();
    out.back() = pts.back();
    return out;
}

// The boundaries of one side, in the order the lane lists them, chained end to start: a piece drawn the other
// way (sources that store a shared boundary once, for lanes of both directions) is reversed.
std::vector<Eigen::Vector2d> side_polyline(const hdmap::Map& map, const std::vector<int>& indices) {
    std::vector<Eigen::Vector2d> chain;
    size_t pieces = 0;
    for (const int index : indices) {
        if (index < 0 || static_cast<size_t>(index) >= map.boundaries.size()) continue;
        std::vector<Eigen::Vector2d> piece = without_repeats(map.boundaries[static_cast<size_t>(index)].points_local);
        if (piece.empty()) continue;
        if (chain.empty()) {
            chain = std::move(piece);
            pieces = 1;
            continue;
        }
        const auto d = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return (a - b).norm(); };
        // With one piece so far its direction is still open: it is whichever meets the second piece best.
        const double at_back = std::min(d(chain.back(), piece.front()), d(chain.back(), piece.back()));
        const double at_front = std::min(d(chain.front(), piece.front()), d(chain.front(), piece.back()));
        if (pieces == 1 && at_front < at_back) std::reverse(chain.begin(), chain.end());
        if (d(chain.back(), piece.back()) < d(chain.back(), piece.front())) std::reverse(piece.begin(), piece.end());
        for (const Eigen::Vector2d& p : piece)
            if (p != chain.back()) chain.push_back(p);
        ++pieces;
    }
    return chain;
}

// Node positions of one lane: max(1, round(L / step)) equal pieces by arc length; a single node for a lane of
// (nearly) zero length.
std::vector<Eigen::Vector2d> lane_nodes(const std::vector<Eigen::Vector2d>& centerline, size_t lane, double step_m) {
    const std::vector<Eigen::Vector2d> pts = detail::distinct_points(centerline, lane, "host::eval::lane_node_graph");
    if (pts.empty()) return {};
    const std::vector<double> arc = detail::arc_lengths(pts);
    if (arc.back() < 1e-9) return {pts.front()};
    std::vector<double> cuts{0.0};
    detail::append_equal_cuts(0.0, arc.back(), step_m, cuts);
    cuts.push_back(arc.back());
    std::vector<Eigen::Vector2d> out = points_at(pts, arc, cuts);
    out.back() = pts.back();
    return out;
}

int32_t find_root(std::vector<int32_t>& parent, int32_t v) {
    while (parent[static_cast<size_t>(v)] != v) {
        parent[static_cast<size_t>(v)] = parent[static_cast<size_t>(parent[static_cast<size_t>(v)])];
        v = parent[static_cast<size_t>(v)];
    }
    return v;
}

// Merges the union-find classes into single nodes (each at the position of its lowest-index member, which is
// its root because unions keep the smaller root) and renumbers nodes, edges and lane node lists.
void merge_joints(LaneNodeGraph& g, std::vector<int32_t>& parent) {
    std::vector<int32_t> new_index(g.points_local.size(), -1);
    std::vector<Eigen::Vector2d> points;
    for (size_t v = 0; v < g.points_local.size(); ++v) {
        if (find_root(parent, static_cast<int32_t>(v)) != static_cast<int32_t>(v)) continue;
        new_index[v] = static_cast<int32_t>(points.size());
        points.push_back(g.points_local[v]);
    }
    const auto renumber = [&](int32_t v) { return new_index[static_cast<size_t>(find_root(parent, v))]; };
    std::vector<LaneNodeGraph::Edge> edges;
    for (LaneNodeGraph::Edge e : g.edges) {
        e.from = renumber(e.from);
        e.to = renumber(e.to);
        if (e.from != e.to) edges.push_back(e);
    }
    for (std::vector<int32_t>& nodes : g.lane_nodes)
        for (int32_t& v : nodes) v = renumber(v);
    g.points_local = std::move(points);
    g.edges = std::move(edges);
}

// Which end of line `a` is nearer to either end of line `b`: +1 its back, -1 its front.
int nearer_end(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b) {
    const auto gap = [&](const Eigen::Vector2d& p) { return std::min((p - b.front()).norm(), (p - b.back()).norm()); };
    const double front = gap(a.front()), back = gap(a.back());
    return back < front ? 1 : (front < back ? -1 : 0);
}

// The direction of travel of derived mid-lines, from the links: a lane ends where its successors start and
// starts where its predecessors end. Handedness alone is not enough: in the Lanelet2 Karlsruhe example 57 of
// 267 links join lanelets whose left bound lies on the right of the direction its reader gives them (the left
// bound's order, which also defines their links). The links are what routes follow, so they decide; the
// boundaries' handedness (mid_line) only where a lane has no link or its links are split evenly.
void orient_by_links(const hdmap::Map& map, const std::vector<size_t>& derived,
                     std::vector<std::vector<Eigen::Vector2d>>& lines) {
    std::vector<int> votes(lines.size(), 0);  // > 0: as it is, < 0: reversed
    const auto usable = [&](size_t l) { return lines[l].size() >= 2; };
    for (size_t l = 0; l < map.lanes.size(); ++l) {
        for (const int s_int : map.lanes[l].successors) {
            if (s_int < 0 || static_cast<size_t>(s_int) >= lines.size()) continue;
            const auto s = static_cast<size_t>(s_int);
            if (s == l || !usable(l) || !usable(s)) continue;
            votes[l] += nearer_end(lines[l], lines[s]);  // l's back meets s
            votes[s] -= nearer_end(lines[s], lines[l]);  // s's front meets l
        }
    }
    for (const size_t l : derived)
        if (votes[l] < 0) std::reverse(lines[l].begin(), lines[l].end());
}

}  // namespace

LaneGraphOptions LaneGraphOptions::from_pixels(double m_per_px) {
    LaneGraphOptions o;
    o.node_step_m = 2.0 * m_per_px;
    o.match_radius_m = 8.0 * m_per_px;
    o.topo_budget_m = 400.0 * m_per_px;
    return o;
}

void validate(const LaneGraphOptions& o) {
    const auto positive = [](double v, const char* field) {
        if (!std::isfinite(v) || v <= 0.0)
            throw Error(std::string("host::eval::LaneGraphOptions: ") + field + " must be > 0");
    };
    positive(o.node_step_m, "node_step_m");
    positive(o.match_radius_m, "match_radius_m");
    positive(o.topo_budget_m, "topo_budget_m");
    if (!std::isfinite(o.joint_merge_m) || o.joint_merge_m < 0.0)
        throw Error("host::eval::LaneGraphOptions: joint_merge_m must be >= 0");
    if (o.topo_seed_stride < 1) throw Error("host::eval::LaneGraphOptions: topo_seed_stride must be >= 1");
    if (!(o.route_min_coverage >= 0.0 && o.route_min_coverage <= 1.0))
        throw Error("host::eval::LaneGraphOptions: route_min_coverage must be in [0, 1]");
    if (o.max_route_pairs < 0) throw Error("host::eval::LaneGraphOptions: max_route_pairs must be >= 0");
    if (o.max_route_sources < 0) throw Error("host::eval::LaneGraphOptions: max_route_sources must be >= 0");
}

std::vector<Eigen::Vector2d> mid_line(const std::vector<Eigen::Vector2d>& left_in,
                                      const std::vector<Eigen::Vector2d>& right_in) {
    const std::vector<Eigen::Vector2d> left = without_repeats(left_in);
    std::vector<Eigen::Vector2d> right = without_repeats(right_in);
    if (left.size() < 2 || right.size() < 2) return {};
    const double same = (left.front() - right.front()).norm() + (left.back() - right.back()).norm();
    const double crossed = (left.front() - right.back()).norm() + (left.back() - right.front()).norm();
    if (crossed < same) std::reverse(right.begin(), right.end());
    const double longer_m = std::max(hdmap::polyline_length_m(left), hdmap::polyline_length_m(right));
    const size_t n = 2 + static_cast<size_t>(std::ceil(longer_m / kMidLineStepM));
    const std::vector<Eigen::Vector2d> l = resample_fractions(left, n), r = resample_fractions(right, n);
    std::vector<Eigen::Vector2d> mid(n);
    double handedness = 0.0;  // > 0: the left boundary lies on the left of the mid-line's direction
    for (size_t k = 0; k < n; ++k) {
        mid[k] = 0.5 * (l[k] + r[k]);
        if (k > 0) handedness += cross(mid[k] - mid[k - 1], l[k] - r[k]);
    }
    if (handedness < 0.0) std::reverse(mid.begin(), mid.end());
    return mid;
}

std::vector<std::vector<Eigen::Vector2d>> lane_centerlines(const hdmap::Map& map) {
    std::vector<std::vector<Eigen::Vector2d>> out;
    std::vector<size_t> derived;
    out.reserve(map.lanes.size());
    for (const hdmap::Lane& lane : map.lanes) {
        if (without_repeats(lane.centerline_local).size() >= 2) {
            out.push_back(lane.centerline_local);
            continue;
        }
        out.push_back(mid_line(side_polyline(map, lane.left), side_polyline(map, lane.right)));
        if (out.back().size() >= 2)
            derived.push_back(out.size() - 1);
        else
            out.back() = lane.centerline_local;  // a single point, or nothing
    }
    orient_by_links(map, derived, out);
    return out;
}

LaneNodeGraph lane_node_graph(const hdmap::Map& map, const LaneGraphOptions& options) {
    validate(options);
    const std::vector<std::vector<Eigen::Vector2d>> centerlines = lane_centerlines(map);
    LaneNodeGraph g;
    g.lane_nodes.resize(map.lanes.size());
    g.successors.resize(map.lanes.size());
    for (size_t l = 0; l < map.lanes.size(); ++l) {
        for (const Eigen::Vector2d& p : lane_nodes(centerlines[l], l, options.node_step_m)) {
            const auto v = static_cast<int32_t>(g.points_local.size());
            if (!g.lane_nodes[l].empty()) {
                const int32_t u = g.lane_nodes[l].back();
                g.edges.push_back({u, v, (p - g.points_local[static_cast<size_t>(u)]).norm()});
            }
            g.points_local.push_back(p);
            g.lane_nodes[l].push_back(v);
        }
        for (const int s : map.lanes[l].successors)
            if (s >= 0 && static_cast<size_t>(s) < map.lanes.size()) g.successors[l].push_back(s);
    }
    std::vector<int32_t> parent(g.points_local.size());
    std::iota(parent.begin(), parent.end(), 0);
    for (size_t l = 0; l < map.lanes.size(); ++l) {
        if (g.lane_nodes[l].empty()) continue;
        const int32_t end = g.lane_nodes[l].back();
        for (const int32_t s : g.successors[l]) {
            if (g.lane_nodes[static_cast<size_t>(s)].empty()) continue;
            const int32_t start = g.lane_nodes[static_cast<size_t>(s)].front();
            const double gap_m =
                (g.points_local[static_cast<size_t>(end)] - g.points_local[static_cast<size_t>(start)]).norm();
            if (gap_m > options.joint_merge_m) {
                g.edges.push_back({end, start, gap_m});  // topology only: no nodes along a gap
                continue;
            }
            const int32_t a = find_root(parent, end), b = find_root(parent, start);
            parent[static_cast<size_t>(std::max(a, b))] = std::min(a, b);
        }
    }
    merge_joints(g, parent);
    return g;
}

double PrecisionRecall::f1() const {
    if (std::isnan(precision) && std::isnan(recall)) return kNaN;
    const double p = std::isnan(precision) ? 0.0 : precision, r = std::isnan(recall) ? 0.0 : recall;
    return p + r > 0.0 ? 2.0 * p * r / (p + r) : 0.0;
}

double RoutingMetrics::connected_share() const {
    return checked_pairs > 0 ? static_cast<double>(connected_pairs) / static_cast<double>(checked_pairs) : kNaN;
}

double RoutingMetrics::connected_of_mapped_share() const {
    return mapped_pairs > 0 ? static_cast<double>(connected_pairs) / static_cast<double>(mapped_pairs) : kNaN;
}

LaneGraphMetrics lane_graph_metrics(const hdmap::Map& constructed, const hdmap::Map& ground_truth,
                                    const LaneGraphOptions& options) {
    const LaneNodeGraph c = lane_node_graph(constructed, options);
    const LaneNodeGraph g = lane_node_graph(ground_truth, options);
    detail::GeoTopo gt = detail::geo_topo(c, g, options);
    gt.metrics.routing = detail::routing(c, g, gt, options);
    // The reverse check reads the same node pairs with the roles swapped (the order by distance is kept). Run
    // side by side on two threads it saved 2 s of a 300 km map's 37 s of scoring for 0.6 GB more memory.
    gt.metrics.routing_reverse = detail::routing(g, c, gt, options, true);
    return gt.metrics;
}

std::vector<hdmap::Lane> lanes_from_graph(const hdmap::LaneGraph& graph) {
    const size_t n = graph.nodes_m.size();
    std::vector<std::vector<int32_t>> out(n);
    std::vector<int32_t> in_edge(n, -1), in_degree(n, 0);
    for (size_t e = 0; e < graph.edges.size(); ++e) {
        const hdmap::LaneGraph::Edge& edge = graph.edges[e];
        if (edge.from < 0 || edge.to < 0 || static_cast<size_t>(edge.from) >= n || static_cast<size_t>(edge.to) >= n)
            throw Error("host::eval::lanes_from_graph: edge " + std::to_string(e) + " refers to a missing node");
        out[static_cast<size_t>(edge.from)].push_back(static_cast<int32_t>(e));
        ++in_degree[static_cast<size_t>(edge.to)];
        in_edge[static_cast<size_t>(edge.to)] = static_cast<int32_t>(e);
    }
    // A chain goes on through a node with one edge in and one out, of the same kind as the chain.
    const auto passes = [&](int32_t v) {
        const auto u = static_cast<size_t>(v);
        return in_degree[u] == 1 && out[u].size() == 1 &&
               graph.edges[static_cast<size_t>(in_edge[u])].is_link ==
                   graph.edges[static_cast<size_t>(out[u][0])].is_link;
    };
    std::vector<bool> used(graph.edges.size(), false);
    std::vector<hdmap::Lane> lanes;
    std::vector<int32_t> start_node, end_node;
    const auto follow = [&](int32_t e) {
        hdmap::Lane lane;
        const hdmap::LaneGraph::Edge& first = graph.edges[static_cast<size_t>(e)];
        lane.kind = first.is_link ? "link" : "way";
        lane.is_intersection = first.is_link;
        lane.source_id = "edge " + std::to_string(e);
        lane.centerline_local.push_back(graph.nodes_m[static_cast<size_t>(first.from)]);
        start_node.push_back(first.from);
        int32_t v = first.from;
        while (e >= 0 && !used[static_cast<size_t>(e)]) {
            used[static_cast<size_t>(e)] = true;
            v = graph.edges[static_cast<size_t>(e)].to;
            lane.centerline_local.push_back(graph.nodes_m[static_cast<size_t>(v)]);
            e = passes(v) ? out[static_cast<size_t>(v)][0] : -1;
        }
        end_node.push_back(v);
        lanes.push_back(std::move(lane));
    };
    for (size_t v = 0; v < n; ++v)
        if (!passes(static_cast<int32_t>(v)))
            for (const int32_t e : out[v]) follow(e);
    for (size_t e = 0; e < graph.edges.size(); ++e)  // cycles: no node where a chain must start
        if (!used[e]) follow(static_cast<int32_t>(e));
    std::vector<std::vector<int>> starting_at(n);
    for (size_t l = 0; l < lanes.size(); ++l)
        starting_at[static_cast<size_t>(start_node[l])].push_back(static_cast<int>(l));
    for (size_t l = 0; l < lanes.size(); ++l) lanes[l].successors = starting_at[static_cast<size_t>(end_node[l])];
    return lanes;
}

hdmap::Map aerial_lane_graph_map(const hdmap::AerialLanesTile& tile) {
    hdmap::Map map;
    map.crs = geo::LocalFrame(tile.centre_wgs84()).crs();
    map.source_crs = "aerial-lanes image frame (north-up, metres from the tile centre; approximate georeference)";
    map.lanes = lanes_from_graph(tile.graph);
    return map;
}

}  // namespace host::eval
