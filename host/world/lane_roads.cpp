#include "host/world/lane_roads.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Dense>

#include "host/world/scene.h"

namespace host::world {

namespace {

// The lane graph's way chains (host/hdmap), without the slivers shorter than 0.5 m.
std::vector<Polyline> road_chains(const hdmap::LaneGraph& g) {
    std::vector<Polyline> chains;
    for (auto& c : hdmap::way_chains(g))
        if (length_m(c) > 0.5) chains.push_back(std::move(c));
    return chains;
}

struct Seg {
    Eigen::Vector2d a, b;
    int chain;
};

struct Hit {
    int chain = -1;
    double along_m = 0;   // distance along the probe ray
    Eigen::Vector2d dir;  // the neighbour's direction
};

class Probe {
public:
    Probe(const std::vector<Polyline>& chains, const LaneRoadsConfig& cfg) : cfg_(cfg) {
        std::vector<Eigen::Vector2d> lo, hi;
        for (std::size_t c = 0; c < chains.size(); ++c)
            for (std::size_t i = 1; i < chains[c].size(); ++i) {
                segs_.push_back({chains[c][i - 1], chains[c][i], static_cast<int>(c)});
                lo.push_back(chains[c][i - 1].cwiseMin(chains[c][i]));
                hi.push_back(chains[c][i - 1].cwiseMax(chains[c][i]));
            }
        grid_ = BoxGrid(lo, hi, 16.0);
    }
    // The nearest other chain crossed by the ray p + u n, u in [min_gap, max_gap], running (anti)parallel to d.
    Hit cast(const Eigen::Vector2d& p, const Eigen::Vector2d& n, const Eigen::Vector2d& d, int self) const {
        const Eigen::Vector2d q0 = p + cfg_.min_gap_m * n, q1 = p + cfg_.max_gap_m * n;
        grid_.query(q0.cwiseMin(q1), q0.cwiseMax(q1), ids_);
        Hit best;
        best.along_m = 1e300;
        const double cos_max = std::cos(cfg_.max_angle_deg * M_PI / 180.0);
        for (int k : ids_) {
            const Seg& s = segs_[static_cast<std::size_t>(k)];
            if (s.chain == self) continue;
            const Eigen::Vector2d e = s.b - s.a;
            const double len = e.norm();
            const double cos_dir = cfg_.same_direction_only ? e.dot(d) / std::max(len, 1e-300)
                                                            : std::abs(e.dot(d)) / std::max(len, 1e-300);
            if (len < 1e-9 || cos_dir < cos_max) continue;
            // p + u n = a + v e
            const double den = n.x() * (-e.y()) - n.y() * (-e.x());
            if (std::abs(den) < 1e-12) continue;
            const Eigen::Vector2d r = s.a - p;
            const double u = (r.x() * (-e.y()) - r.y() * (-e.x())) / den;
            const double v = (n.x() * r.y() - n.y() * r.x()) / den;
            if (v < 0 || v > 1 || u < cfg_.min_gap_m || u > cfg_.max_gap_m || u >= best.along_m) continue;
            best = {s.chain, u, e / len};
        }
        return best;
    }

private:
    const LaneRoadsConfig& cfg_;
    std::vector<Seg> segs_;
    BoxGrid grid_;
    mutable std::vector<int> ids_;
};

struct Sample {
    Eigen::Vector2d centre;
    int fwd = 1, bwd = 0;
    bool owned = false;
};

// roads_from_lane_graph, appending to `roads`, and to `extended` whether each road's start and end were reached on
// into the intersection by extend_ends_m.
void derive_roads(const hdmap::LaneGraph& graph, const LaneRoadsConfig& cfg, std::vector<CentrelineRoad>& roads,
                  std::vector<std::array<bool, 2>>& extended) {
    const std::vector<Polyline> chains = road_chains(graph);
    const Probe probe(chains, cfg);
    for (std::size_t c = 0; c < chains.size(); ++c) {
        const Polyline line = resample(chains[c], cfg.sample_step_m);
        const std::vector<double> s = arc_lengths(line);
        std::vector<Sample> samples(line.size());
        for (std::size_t i = 0; i < line.size(); ++i) {
            const Eigen::Vector2d d = tangent_at(line, s, s[i]), n(-d.y(), d.x());
            Sample& sm = samples[i];
            int owner = static_cast<int>(c);
            double left = 0, right = 0;
            for (double side : {1.0, -1.0}) {  // hop from neighbour to neighbour across the carriageway
                Eigen::Vector2d p = line[i];
                int self = static_cast<int>(c);
                double off = 0;
                for (int hop = 0; hop < 8; ++hop) {
                    const Hit h = probe.cast(p, side * n, d, self);
                    if (h.chain < 0) break;
                    off += h.along_m;
                    p += h.along_m * side * n;
                    self = h.chain;
                    owner = std::min(owner, h.chain);
                    (h.dir.dot(d) > 0 ? sm.fwd : sm.bwd) += 1;
                }
                (side > 0 ? left : right) = off;
            }
            sm.owned = owner == static_cast<int>(c);
            sm.centre = line[i] + 0.5 * (left - right) * n;
        }
        // A majority over 5 samples smooths flicker of the cross-section at lane ends.
        std::vector<Sample> smooth = samples;
        for (std::size_t i = 0; i < samples.size(); ++i) {
            int owned = 0, votes = 0;
            for (std::size_t k = i >= 2 ? i - 2 : 0; k < std::min(samples.size(), i + 3); ++k)
                owned += samples[k].owned, ++votes;
            smooth[i].owned = 2 * owned > votes;
        }
        for (std::size_t i = 0; i < smooth.size();) {
            if (!smooth[i].owned) {
                ++i;
                continue;
            }
            std::size_t j = i;
            while (j + 1 < smooth.size() && smooth[j + 1].owned && smooth[j + 1].fwd == smooth[i].fwd &&
                   smooth[j + 1].bwd == smooth[i].bwd)
                ++j;
            Polyline pts;
            for (std::size_t k = i; k <= j; ++k) pts.push_back(smooth[k].centre);
            const std::array<bool, 2> ext = {pts.size() >= 2 && i == 0, pts.size() >= 2 && j + 1 == smooth.size()};
            if (ext[0]) pts.insert(pts.begin(), pts[0] + cfg.extend_ends_m * (pts[0] - pts[1]).normalized());
            if (ext[1]) pts.push_back(pts.back() + cfg.extend_ends_m * (pts.back() - pts[pts.size() - 2]).normalized());
            if (pts.size() >= 2 && length_m(pts) >= cfg.min_road_m) {
                CentrelineRoad r;
                r.centre_local = std::move(pts);
                r.lanes_forward = smooth[i].fwd;
                r.lanes_backward = smooth[i].bwd;
                r.oneway = smooth[i].bwd == 0;
                const int lanes = r.lanes();
                r.highway = lanes >= 6 ? "primary" : lanes >= 4 ? "secondary" : lanes >= 3 ? "tertiary" : "residential";
                roads.push_back(std::move(r));
                extended.push_back(ext);
            }
            i = j + 1;
        }
    }
}

// One end of a derived road: where it is and which way it leaves the road.
struct RoadEnd {
    int road = 0, side = 0;  // side 0: the start, 1: the end
    Eigen::Vector2d p, out;
    std::vector<int> links;  // the link components (lanes inside one intersection) with a node near the end
};

int find(std::vector<int>& parent, int i) {
    while (parent[static_cast<std::size_t>(i)] != i)
        i = parent[static_cast<std::size_t>(i)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    return i;
}

// Road ends grouped into junctions (union-find): ends near one link component and near each other, and ends that
// continue one another (through a grid, so the cost grows with the ends).
std::vector<int> group_ends(const std::vector<RoadEnd>& ends, int components, const RoadJunctionConfig& cfg) {
    std::vector<int> parent(ends.size());
    for (std::size_t i = 0; i < ends.size(); ++i) parent[i] = static_cast<int>(i);
    const auto join = [&](int a, int b) { parent[static_cast<std::size_t>(find(parent, b))] = find(parent, a); };
    // Within one intersection's links, single linkage over junction_m (an intersection is a few dozen ends at most).
    std::vector<std::vector<int>> at(static_cast<std::size_t>(components));
    for (std::size_t i = 0; i < ends.size(); ++i)
        for (int c : ends[i].links) at[static_cast<std::size_t>(c)].push_back(static_cast<int>(i));
    for (const std::vector<int>& m : at)
        for (std::size_t x = 0; x < m.size(); ++x)
            for (std::size_t y = x + 1; y < m.size(); ++y) {
                const RoadEnd& a = ends[static_cast<std::size_t>(m[x])];
                const RoadEnd& b = ends[static_cast<std::size_t>(m[y])];
                if (a.road != b.road && (a.p - b.p).norm() <= cfg.junction_m) join(m[x], m[y]);
            }
    std::vector<Eigen::Vector2d> pts;
    for (const RoadEnd& e : ends) pts.push_back(e.p);
    const double reach = cfg.continuation_m;
    const BoxGrid grid(pts, pts, std::max(reach, 1.0));
    const double cos_cont = std::cos(cfg.continuation_deg * M_PI / 180.0);
    std::vector<int> near;
    for (std::size_t i = 0; i < ends.size(); ++i) {
        const RoadEnd& a = ends[i];
        grid.query(a.p - Eigen::Vector2d::Constant(reach), a.p + Eigen::Vector2d::Constant(reach), near);
        for (int k : near) {
            const RoadEnd& b = ends[static_cast<std::size_t>(k)];
            if (k <= static_cast<int>(i) || b.road == a.road) continue;
            const Eigen::Vector2d d = b.p - a.p;
            const double lateral = std::abs(a.out.x() * d.y() - a.out.y() * d.x());
            if (d.norm() <= reach && lateral <= cfg.continuation_lateral_m && a.out.dot(b.out) <= -cos_cont)
                join(static_cast<int>(i), k);
        }
    }
    for (std::size_t i = 0; i < ends.size(); ++i) parent[i] = find(parent, static_cast<int>(i));
    return parent;
}

// The link lanes' connected pieces: component of every node (-1: on no link edge) and their number.
int link_components(const hdmap::LaneGraph& g, std::vector<int>& component) {
    std::vector<int> parent(g.nodes_m.size());
    for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
    std::vector<bool> on_link(g.nodes_m.size(), false);
    for (const auto& e : g.edges)
        if (e.is_link) {
            on_link[static_cast<std::size_t>(e.from)] = on_link[static_cast<std::size_t>(e.to)] = true;
            parent[static_cast<std::size_t>(find(parent, e.to))] = find(parent, e.from);
        }
    component.assign(g.nodes_m.size(), -1);
    std::vector<int> id(g.nodes_m.size(), -1);
    int n = 0;
    for (std::size_t i = 0; i < parent.size(); ++i) {
        if (!on_link[i]) continue;
        int& c = id[static_cast<std::size_t>(find(parent, static_cast<int>(i)))];
        if (c < 0) c = n++;
        component[i] = c;
    }
    return n;
}

// Where the ends' roads would meet if each ran on straight: the point nearest (least squares) to every end's
// line, so that straight roads crossing meet where they cross without a bend. Parallel ends (a road continuing)
// leave that ill-posed along them: a slight pull to the ends' centroid decides there. Nearly parallel roads side
// by side would meet far off: a point more than `slack` beyond the ends' spread gives way to the centroid.
Eigen::Vector2d meeting_point(const std::vector<RoadEnd>& ends, const std::vector<int>& members, double slack) {
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (int i : members) centroid += ends[static_cast<std::size_t>(i)].p;
    centroid /= static_cast<double>(members.size());
    double spread = 0;
    for (int i : members) spread = std::max(spread, (ends[static_cast<std::size_t>(i)].p - centroid).norm());
    constexpr double kPull = 1e-3;
    Eigen::Matrix2d a = kPull * static_cast<double>(members.size()) * Eigen::Matrix2d::Identity();
    Eigen::Vector2d b = a * centroid;
    for (int i : members) {
        const RoadEnd& e = ends[static_cast<std::size_t>(i)];
        const Eigen::Matrix2d across = Eigen::Matrix2d::Identity() - e.out * e.out.transpose();
        a += across;
        b += across * e.p;
    }
    const Eigen::Vector2d p = a.ldlt().solve(b);
    return p.allFinite() && (p - centroid).norm() <= spread + slack ? p : centroid;
}

}  // namespace

std::vector<CentrelineRoad> roads_from_lane_graph(const hdmap::LaneGraph& graph, const LaneRoadsConfig& cfg) {
    std::vector<CentrelineRoad> roads;
    std::vector<std::array<bool, 2>> extended;
    derive_roads(graph, cfg, roads, extended);
    return roads;
}

DerivedRoads derive_road_network(const hdmap::LaneGraph& lanes, const hdmap::LaneGraph& extra,
                                 const LaneRoadsConfig& cfg, const RoadJunctionConfig& jcfg) {
    DerivedRoads net;
    std::vector<std::array<bool, 2>> extended;
    derive_roads(lanes, cfg, net.roads, extended);
    net.from_lanes = net.roads.size();
    if (!extra.edges.empty()) derive_roads(extra, cfg, net.roads, extended);
    std::vector<int> component;
    const int components = link_components(lanes, component);
    std::vector<Eigen::Vector2d> link_nodes;
    std::vector<int> link_component;
    for (std::size_t v = 0; v < lanes.nodes_m.size(); ++v)
        if (component[v] >= 0) link_nodes.push_back(lanes.nodes_m[v]), link_component.push_back(component[v]);
    const BoxGrid links(link_nodes, link_nodes, std::max(jcfg.link_m, 1.0));
    std::vector<RoadEnd> ends;
    std::vector<int> near;
    for (std::size_t r = 0; r < net.roads.size(); ++r) {
        const Polyline& c = net.roads[r].centre_local;
        for (int side : {0, 1}) {
            RoadEnd e;
            e.road = static_cast<int>(r), e.side = side;
            e.p = side ? c.back() : c.front();
            e.out = (e.p - (side ? c[c.size() - 2] : c[1])).normalized();
            links.query(e.p - Eigen::Vector2d::Constant(jcfg.link_m), e.p + Eigen::Vector2d::Constant(jcfg.link_m),
                        near);
            for (int k : near)
                if ((link_nodes[static_cast<std::size_t>(k)] - e.p).norm() <= jcfg.link_m)
                    e.links.push_back(link_component[static_cast<std::size_t>(k)]);
            std::sort(e.links.begin(), e.links.end());
            e.links.erase(std::unique(e.links.begin(), e.links.end()), e.links.end());
            ends.push_back(e);
        }
    }
    const std::vector<int> group = group_ends(ends, components, jcfg);
    // Members of each group (in end order, so the result does not depend on the grid).
    std::vector<std::vector<int>> members(ends.size());
    for (std::size_t i = 0; i < ends.size(); ++i)
        members[static_cast<std::size_t>(group[i])].push_back(static_cast<int>(i));
    for (const std::vector<int>& m : members) {
        if (m.size() < 2) continue;
        // One end per road: a road whose two ends fall in one group keeps its first (no way from a node to itself).
        std::vector<int> joined;
        for (int i : m) {
            const int road = ends[static_cast<std::size_t>(i)].road;
            bool seen = false;
            for (int k : joined) seen = seen || ends[static_cast<std::size_t>(k)].road == road;
            if (!seen) joined.push_back(i);
        }
        if (joined.size() < 2) continue;
        const Eigen::Vector2d centre = meeting_point(ends, joined, jcfg.continuation_m);
        const int j = static_cast<int>(net.junctions.size());
        net.junctions.push_back(centre);
        for (int i : joined) {
            const RoadEnd& e = ends[static_cast<std::size_t>(i)];
            CentrelineRoad& road = net.roads[static_cast<std::size_t>(e.road)];
            Polyline& c = road.centre_local;
            // The reach into the intersection stood in for the way to the junction: replace it.
            const bool ext = extended[static_cast<std::size_t>(e.road)][static_cast<std::size_t>(e.side)];
            if (e.side) {
                road.to_junction = j;
                if (ext && c.size() > 2) c.pop_back();
                if ((c.back() - centre).norm() > 1e-6) c.push_back(centre);
            } else {
                road.from_junction = j;
                if (ext && c.size() > 2) c.erase(c.begin());
                if ((c.front() - centre).norm() > 1e-6) c.insert(c.begin(), centre);
            }
        }
    }
    return net;
}

hdmap::LaneGraph lane_graph_of(const hdmap::Map& map) {
    hdmap::LaneGraph g;
    const std::vector<Polyline> centres = lane_centrelines(map);
    std::vector<int> first(map.lanes.size(), -1), last(map.lanes.size(), -1);
    for (std::size_t l = 0; l < map.lanes.size(); ++l) {
        const Polyline& c = centres[l];
        if (c.size() < 2) continue;
        first[l] = static_cast<int>(g.nodes_m.size());
        for (const auto& p : c) g.nodes_m.push_back(p);
        last[l] = static_cast<int>(g.nodes_m.size()) - 1;
        for (int k = first[l]; k < last[l]; ++k) g.edges.push_back({k, k + 1, map.lanes[l].is_intersection});
    }
    // Consecutive lanes meet: the end node of a lane is joined to each successor's start by a (short) edge.
    for (std::size_t l = 0; l < map.lanes.size(); ++l) {
        if (last[l] < 0) continue;
        for (int s : map.lanes[l].successors) {
            const auto su = static_cast<std::size_t>(s);
            if (first[su] < 0) continue;
            const bool link =
                map.lanes[l].is_intersection || map.lanes[su].is_intersection || map.lanes[l].successors.size() > 1;
            g.edges.push_back({last[l], first[su], link});
        }
    }
    return g;
}

hdmap::LaneGraph lone_line_graph(const hdmap::Map& map) {
    std::vector<bool> bounds_a_lane(map.boundaries.size(), false);
    for (const hdmap::Lane& lane : map.lanes)
        for (const std::vector<int>* side : {&lane.left, &lane.right})
            for (int b : *side)
                if (b >= 0 && static_cast<std::size_t>(b) < map.boundaries.size())
                    bounds_a_lane[static_cast<std::size_t>(b)] = true;
    hdmap::LaneGraph g;
    for (std::size_t b = 0; b < map.boundaries.size(); ++b) {
        const hdmap::Boundary& line = map.boundaries[b];
        if (bounds_a_lane[b] || !line.lane_class() || line.points_local.size() < 2) continue;
        const int first = static_cast<int>(g.nodes_m.size());
        for (const auto& p : line.points_local) g.nodes_m.push_back(p);
        for (int k = first; k + 1 < static_cast<int>(g.nodes_m.size()); ++k) g.edges.push_back({k, k + 1, false});
    }
    return g;
}

}  // namespace host::world
