// Roads -> chains: the OSM ways split at junction nodes (the rule of host::osm::build_road_graph, on local
// points), then joined again through degree-2 nodes that are plain continuations, so a line that runs through
// such a node (a way split where a tag changes) is one line, and only real junctions cut the lanes.
#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

#include "host/lanelet/detail.h"

namespace host::lanelet::detail {
namespace {

struct Edge {
    int road = 0;
    Polyline pts;
    std::int64_t from = 0, to = 0;  // node ids
};

// Per-point node ids: given, ends only (interior fresh) or all fresh. Fresh ids are negative: OSM ids are not.
std::vector<std::int64_t> node_ids_of(const LaneletRoad& r, std::int64_t& fresh) {
    const std::size_t n = r.centre_local.size();
    std::vector<std::int64_t> ids(n);
    for (std::size_t i = 0; i < n; ++i) ids[i] = --fresh;
    if (r.node_ids.size() == n)
        ids = r.node_ids;
    else if (r.node_ids.size() == 2 && n >= 2)
        ids.front() = r.node_ids.front(), ids.back() = r.node_ids.back();
    return ids;
}

std::vector<Edge> split_roads(std::span<const LaneletRoad> roads) {
    std::int64_t fresh = 0;
    std::vector<std::vector<std::int64_t>> ids(roads.size());
    std::vector<Polyline> pts(roads.size());
    std::unordered_map<std::int64_t, int> uses;
    for (std::size_t r = 0; r < roads.size(); ++r) {
        const std::vector<std::int64_t> all = node_ids_of(roads[r], fresh);
        for (std::size_t i = 0; i < all.size(); ++i) {
            // Consecutive duplicate points (and ids) are one node.
            if (!pts[r].empty() &&
                ((roads[r].centre_local[i] - pts[r].back()).norm() < 1e-6 || all[i] == ids[r].back()))
                continue;
            pts[r].push_back(roads[r].centre_local[i]);
            ids[r].push_back(all[i]);
        }
        for (std::int64_t id : ids[r]) ++uses[id];
    }
    std::vector<Edge> edges;
    for (std::size_t r = 0; r < roads.size(); ++r) {
        if (pts[r].size() < 2) continue;
        std::size_t start = 0;
        for (std::size_t i = 1; i < pts[r].size(); ++i) {
            if (i + 1 != pts[r].size() && uses.at(ids[r][i]) < 2) continue;
            Edge e;
            e.road = static_cast<int>(r);
            e.pts.assign(pts[r].begin() + static_cast<std::ptrdiff_t>(start),
                         pts[r].begin() + static_cast<std::ptrdiff_t>(i) + 1);
            e.from = ids[r][start];
            e.to = ids[r][i];
            edges.push_back(std::move(e));
            start = i;
        }
    }
    return edges;
}

Attrs attrs_of(const LaneletRoad& r, int road, bool reversed, const LaneletConfig& cfg) {
    Attrs a;
    a.road = road;
    a.road_id = std::to_string(r.way_id);
    const bool fwd = r.oneway == osm::Oneway::kForward, bwd = r.oneway == osm::Oneway::kBackward;
    a.travel = fwd   ? (reversed ? Travel::kAgainst : Travel::kAlong)
               : bwd ? (reversed ? Travel::kAlong : Travel::kAgainst)
                     : Travel::kBoth;
    a.lanes = r.lanes;
    a.roundabout = r.roundabout;
    a.lanes_along = reversed ? r.lanes_backward : r.lanes_forward;
    a.lanes_against = reversed ? r.lanes_forward : r.lanes_backward;
    const int n = r.lanes.value_or(r.lanes_forward.value_or(0) + r.lanes_backward.value_or(0));
    a.width_m = r.width_m > 0
                    ? r.width_m
                    : std::max(1, n > 0 ? n : (r.oneway == osm::Oneway::kNo ? 2 : 1)) * cfg.default_lane_width_m;
    return a;
}

// turn:lanes of the traffic that arrives at the way's end (forward) or at its start (backward).
std::string turn_lanes_arriving(const LaneletRoad& r, bool forward) {
    if (forward)
        return !r.turn_lanes_forward.empty()       ? r.turn_lanes_forward
               : r.oneway == osm::Oneway::kForward ? r.turn_lanes
                                                   : "";
    return !r.turn_lanes_backward.empty()       ? r.turn_lanes_backward
           : r.oneway == osm::Oneway::kBackward ? r.turn_lanes
                                                : "";
}

struct EdgeEnd {
    int edge;
    bool at_to;  // the edge's `to` end is at the node
};

double turn_deg(const Eigen::Vector2d& in, const Eigen::Vector2d& out) {
    return std::abs(std::atan2(cross(in, out), in.dot(out))) * 180.0 / M_PI;
}

class ChainBuilder {
public:
    ChainBuilder(std::span<const LaneletRoad> roads, const LaneletConfig& cfg)
        : roads_(roads), cfg_(cfg), edges_(split_roads(roads)) {
        for (std::size_t e = 0; e < edges_.size(); ++e) {
            at_[edges_[e].from].push_back({static_cast<int>(e), false});
            at_[edges_[e].to].push_back({static_cast<int>(e), true});
        }
    }

    Network build() {
        std::vector<bool> used(edges_.size(), false);
        // Chains start at every node that is not a continuation; loops of continuations are cut anywhere.
        for (int pass = 0; pass < 2; ++pass)
            for (std::size_t e = 0; e < edges_.size(); ++e) {
                if (used[e]) continue;
                const bool start_ok = !continues(edges_[e].from);
                if (pass == 0 && !start_ok) continue;
                walk(static_cast<int>(e), used);
            }
        return std::move(net_);
    }

private:
    // The direction away from the node along an edge end, over its first few metres.
    Eigen::Vector2d away(const EdgeEnd& end) const {
        Polyline p = edges_[static_cast<std::size_t>(end.edge)].pts;
        if (end.at_to) std::reverse(p.begin(), p.end());
        return direction_from_start(p, 5.0);
    }
    // A road goes on through a node of two edge ends that turns little and keeps its traffic (a one-way way
    // meeting a two-way one is where a divided road begins: a junction).
    bool continues(std::int64_t node) const {
        const auto& ends = at_.at(node);
        if (ends.size() != 2 || ends[0].edge == ends[1].edge) return false;
        if (turn_deg(-away(ends[0]), away(ends[1])) >= cfg_.chain_max_deg) return false;
        auto travel = [&](const EdgeEnd& end, bool arriving) {  // walking into the node on end 0, out on end 1
            const Edge& e = edges_[static_cast<std::size_t>(end.edge)];
            return attrs_of(roads_[static_cast<std::size_t>(e.road)], e.road, arriving ? !end.at_to : end.at_to, cfg_)
                .travel;
        };
        return travel(ends[0], true) == travel(ends[1], false);
    }
    int vertex(std::int64_t node, const Eigen::Vector2d& p) {
        auto [it, inserted] = vertex_of_.try_emplace(node, static_cast<int>(net_.vertices.size()));
        if (inserted) net_.vertices.push_back({node, p, {}});
        return it->second;
    }
    void walk(int first, std::vector<bool>& used) {
        std::vector<std::pair<int, bool>> seq;  // (edge, reversed)
        int e = first;
        bool rev = false;
        const std::int64_t start = edges_[static_cast<std::size_t>(first)].from;
        while (true) {
            used[static_cast<std::size_t>(e)] = true;
            seq.push_back({e, rev});
            const Edge& ed = edges_[static_cast<std::size_t>(e)];
            const std::int64_t node = rev ? ed.from : ed.to;
            if (node == start || !continues(node)) break;
            const auto& ends = at_.at(node);
            const EdgeEnd next = ends[0].edge == e ? ends[1] : ends[0];
            if (used[static_cast<std::size_t>(next.edge)]) break;
            e = next.edge;
            rev = next.at_to;  // entering the next edge at its `to` end: walk it backwards
        }
        make_chain(seq);
    }
    void make_chain(const std::vector<std::pair<int, bool>>& seq);

    std::span<const LaneletRoad> roads_;
    const LaneletConfig& cfg_;
    std::vector<Edge> edges_;
    std::unordered_map<std::int64_t, std::vector<EdgeEnd>> at_;
    std::unordered_map<std::int64_t, int> vertex_of_;
    Network net_;
};

void ChainBuilder::make_chain(const std::vector<std::pair<int, bool>>& seq) {
    Chain c;
    std::vector<double> part_end_m;
    std::vector<Attrs> part_attrs;
    for (const auto& [e, rev] : seq) {
        const Edge& ed = edges_[static_cast<std::size_t>(e)];
        Polyline p = ed.pts;
        if (rev) std::reverse(p.begin(), p.end());
        c.osm.insert(c.osm.end(), p.begin() + (c.osm.empty() ? 0 : 1), p.end());
        part_end_m.push_back(length_m(c.osm));
        part_attrs.push_back(attrs_of(roads_[static_cast<std::size_t>(ed.road)], ed.road, rev, cfg_));
    }
    c.osm = dedupe(c.osm);
    const double step = cfg_.station_step_m;
    c.ref = smooth(resample(c.osm, step),
                   std::max(0, static_cast<int>(std::lround(0.5 * cfg_.reference_smoothing_m / step))));
    c.tangent = tangents(c.ref);
    for (const auto& t : c.tangent) c.normal.push_back(left_normal(t));
    const int last = c.stations() - 1;
    int k0 = 0;
    for (std::size_t i = 0; i < seq.size(); ++i) {
        const int k1 =
            i + 1 == seq.size() ? last : std::clamp(static_cast<int>(std::lround(part_end_m[i] / step)), k0, last);
        if (k1 > k0 || c.parts.empty())
            c.parts.push_back({k0, std::max(k1, k0), part_attrs[i]});
        else
            c.parts.back().k1 = k1;
        k0 = k1;
    }
    // Ends: vertices, directions away from them, and the turn:lanes of the traffic arriving there.
    const auto& [e0, r0] = seq.front();
    const auto& [e1, r1] = seq.back();
    const Edge& first = edges_[static_cast<std::size_t>(e0)];
    const Edge& lastE = edges_[static_cast<std::size_t>(e1)];
    const std::int64_t n0 = r0 ? first.to : first.from, n1 = r1 ? lastE.from : lastE.to;
    c.v_start = vertex(n0, c.osm.front());
    c.v_end = vertex(n1, c.osm.back());
    c.out_start = direction_from_start(c.osm, 5.0);
    Polyline back(c.osm.rbegin(), c.osm.rend());
    c.out_end = direction_from_start(back, 5.0);
    const LaneletRoad& rs = roads_[static_cast<std::size_t>(first.road)];
    const LaneletRoad& re = roads_[static_cast<std::size_t>(lastE.road)];
    auto way_end = [](const LaneletRoad& r, bool at_last) {  // the node id at that end of the way, if known
        if (r.node_ids.empty()) return std::int64_t{0};
        return at_last ? r.node_ids.back() : r.node_ids.front();
    };
    // Arriving at v_end along the chain: the way's forward traffic if the last edge is not reversed.
    if (way_end(re, !r1) == n1 && n1 > 0) c.turn_at_end = turn_lanes_arriving(re, !r1);
    if (way_end(rs, r0) == n0 && n0 > 0) c.turn_at_start = turn_lanes_arriving(rs, r0);
    const int ci = static_cast<int>(net_.chains.size());
    net_.vertices[static_cast<std::size_t>(c.v_start)].arms.push_back({ci, false});
    net_.vertices[static_cast<std::size_t>(c.v_end)].arms.push_back({ci, true});
    net_.chains.push_back(std::move(c));
}

}  // namespace

const Attrs& Chain::attrs_at(int k) const {
    for (const Part& p : parts)
        if (k <= p.k1) return p.attrs;
    return parts.back().attrs;
}

namespace {

// The parts of the roads inside the box: a way that leaves the imagery is cut where it leaves (a new end node of
// its own), so no lanelet is guessed where no line could be seen. Roads wholly inside are kept as given.
std::vector<LaneletRoad> clip_roads(std::span<const LaneletRoad> roads, const Eigen::Vector2d& lo,
                                    const Eigen::Vector2d& hi) {
    std::vector<LaneletRoad> out;
    std::int64_t fresh = -(std::int64_t{1} << 40);  // below the ids node_ids_of hands out (counting down from 0)
    auto inside = [&](const Eigen::Vector2d& p) {
        return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
    };
    for (const LaneletRoad& r : roads) {
        const Polyline& c = r.centre_local;
        if (std::all_of(c.begin(), c.end(), inside)) {
            out.push_back(r);
            continue;
        }
        const std::vector<std::int64_t> ids = node_ids_of(r, fresh);  // every point's, fresh ones unique
        const auto at = [&](std::size_t i, double t) { return Eigen::Vector2d(c[i] + t * (c[i + 1] - c[i])); };
        LaneletRoad piece = r;
        auto close = [&] {
            if (piece.centre_local.size() >= 2 && length_m(piece.centre_local) >= 1.0) out.push_back(piece);
            piece.centre_local.clear(), piece.node_ids.clear();
        };
        piece.centre_local.clear(), piece.node_ids.clear();
        for (std::size_t i = 0; i + 1 < c.size(); ++i) {
            double t0 = 0, t1 = 1;
            if (!hdmap::clip_segment(c[i], c[i + 1], lo, hi, t0, t1)) {
                close();
                continue;
            }
            if (t0 > 0) close();
            if (piece.centre_local.empty()) {
                piece.centre_local.push_back(t0 > 0 ? at(i, t0) : c[i]);
                piece.node_ids.push_back(t0 > 0 ? --fresh : ids[i]);
            }
            piece.centre_local.push_back(t1 < 1 ? at(i, t1) : c[i + 1]);
            piece.node_ids.push_back(t1 < 1 ? --fresh : ids[i + 1]);
            if (t1 < 1) close();
        }
        close();
    }
    return out;
}

}  // namespace

Network build_network(std::span<const LaneletRoad> roads, const LaneletConfig& cfg) {
    if (cfg.clip_to_data_box && cfg.data_box) {
        const Eigen::Vector2d m = Eigen::Vector2d::Constant(cfg.clip_margin_m);
        const std::vector<LaneletRoad> clipped = clip_roads(roads, (*cfg.data_box)[0] - m, (*cfg.data_box)[1] + m);
        return ChainBuilder(clipped, cfg).build();
    }
    return ChainBuilder(roads, cfg).build();
}

double junction_trim_m(const Network& net, int vertex, const LaneletConfig& cfg) {
    const Vertex& v = net.vertices[static_cast<std::size_t>(vertex)];
    if (v.arms.size() < 2) return 0.0;  // a dead end: the lanes run to the way's end
    double half = 0.0;
    for (const auto& [c, at_end] : v.arms) {
        const Chain& ch = net.chains[static_cast<std::size_t>(c)];
        half = std::max(half, 0.5 * ch.attrs_at(at_end ? ch.stations() - 1 : 0).width_m);
    }
    return half + cfg.junction_margin_m;
}

}  // namespace host::lanelet::detail
