#include "host/world/lane_roads.h"

#include <algorithm>
#include <cmath>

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

}  // namespace

std::vector<CentrelineRoad> roads_from_lane_graph(const hdmap::LaneGraph& graph, const LaneRoadsConfig& cfg) {
    const std::vector<Polyline> chains = road_chains(graph);
    const Probe probe(chains, cfg);
    std::vector<CentrelineRoad> roads;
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
            if (pts.size() >= 2) {
                if (i == 0) pts.insert(pts.begin(), pts[0] + cfg.extend_ends_m * (pts[0] - pts[1]).normalized());
                if (j + 1 == smooth.size())
                    pts.push_back(pts.back() + cfg.extend_ends_m * (pts.back() - pts[pts.size() - 2]).normalized());
            }
            if (pts.size() >= 2 && length_m(pts) >= cfg.min_road_m) {
                CentrelineRoad r;
                r.centre_local = std::move(pts);
                r.lanes_forward = smooth[i].fwd;
                r.lanes_backward = smooth[i].bwd;
                r.oneway = smooth[i].bwd == 0;
                const int lanes = r.lanes();
                r.highway = lanes >= 6 ? "primary" : lanes >= 4 ? "secondary" : lanes >= 3 ? "tertiary" : "residential";
                roads.push_back(std::move(r));
            }
            i = j + 1;
        }
    }
    return roads;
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
