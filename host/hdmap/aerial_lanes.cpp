#include "host/hdmap/aerial_lanes.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <unordered_map>

#include "host/hdmap/detail.h"
#include "host/hdmap/io.h"

namespace host::hdmap {
namespace {

using Polyline = std::vector<Eigen::Vector2d>;

struct Seg {
    Eigen::Vector2d a, b, dir;
    int chain;
};

// A hash grid over chain segments for the lateral probes.
class SegGrid {
public:
    SegGrid(const std::vector<Seg>& segs, double cell_m) : segs_(segs), cell_m_(cell_m) {
        for (std::size_t i = 0; i < segs.size(); ++i) {
            const Eigen::Vector2d lo = segs[i].a.cwiseMin(segs[i].b), hi = segs[i].a.cwiseMax(segs[i].b);
            for (long long cy = cell(lo.y()); cy <= cell(hi.y()); ++cy)
                for (long long cx = cell(lo.x()); cx <= cell(hi.x()); ++cx)
                    cells_[key(cx, cy)].push_back(static_cast<int>(i));
        }
    }
    template <class F>
    void near(const Eigen::Vector2d& p, double r, F f) const {
        std::vector<int> seen;
        for (long long cy = cell(p.y() - r); cy <= cell(p.y() + r); ++cy)
            for (long long cx = cell(p.x() - r); cx <= cell(p.x() + r); ++cx) {
                auto it = cells_.find(key(cx, cy));
                if (it == cells_.end()) continue;
                for (int i : it->second) seen.push_back(i);
            }
        std::sort(seen.begin(), seen.end());
        seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
        for (int i : seen) f(segs_[static_cast<std::size_t>(i)]);
    }

private:
    long long cell(double v) const { return static_cast<long long>(std::floor(v / cell_m_)); }
    static long long key(long long cx, long long cy) { return cx * 1000003LL + cy; }
    const std::vector<Seg>& segs_;
    double cell_m_;
    std::unordered_map<long long, std::vector<int>> cells_;
};

// Where the ray p + t u (t in [t0, t1]) crosses segment s; +inf if it does not.
double ray_hit(const Eigen::Vector2d& p, const Eigen::Vector2d& u, const Seg& s, double t0, double t1) {
    const Eigen::Vector2d e = s.b - s.a;
    const double den = u.x() * e.y() - u.y() * e.x();
    if (std::abs(den) < 1e-12) return INFINITY;
    const Eigen::Vector2d w = s.a - p;
    const double t = (w.x() * e.y() - w.y() * e.x()) / den;
    const double q = (w.x() * u.y() - w.y() * u.x()) / den;
    return (t >= t0 && t <= t1 && q >= 0.0 && q <= 1.0) ? t : INFINITY;
}

struct Sample {
    Eigen::Vector2d p, dir;
};

std::vector<Sample> sample_chain(const Polyline& pts, double step_m) {
    std::vector<Sample> out;
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
        const Eigen::Vector2d d = pts[i + 1] - pts[i];
        const double len = d.norm();
        if (len < 1e-9) continue;
        const int n = std::max(1, static_cast<int>(std::ceil(len / step_m)));
        for (int k = 0; k < n; ++k) out.push_back({pts[i] + d * (static_cast<double>(k) / n), d / len});
    }
    if (pts.size() >= 2 && !out.empty()) out.push_back({pts.back(), out.back().dir});
    return out;
}

}  // namespace

// Chains of "way" edges: maximal paths through nodes with exactly one way edge in and one out.
std::vector<std::vector<Eigen::Vector2d>> way_chains(const LaneGraph& g) {
    const std::size_t n = g.nodes_m.size();
    std::vector<std::vector<int>> out(n);
    std::vector<int> indeg(n, 0);
    for (std::size_t e = 0; e < g.edges.size(); ++e) {
        if (g.edges[e].is_link) continue;
        out[static_cast<std::size_t>(g.edges[e].from)].push_back(static_cast<int>(e));
        ++indeg[static_cast<std::size_t>(g.edges[e].to)];
    }
    auto interior = [&](int v) {
        return indeg[static_cast<std::size_t>(v)] == 1 && out[static_cast<std::size_t>(v)].size() == 1;
    };
    std::vector<bool> used(g.edges.size(), false);
    std::vector<Polyline> chains;
    auto follow = [&](int e) {
        Polyline pts{g.nodes_m[static_cast<std::size_t>(g.edges[static_cast<std::size_t>(e)].from)]};
        while (e >= 0 && !used[static_cast<std::size_t>(e)]) {
            used[static_cast<std::size_t>(e)] = true;
            const int v = g.edges[static_cast<std::size_t>(e)].to;
            pts.push_back(g.nodes_m[static_cast<std::size_t>(v)]);
            e = interior(v) ? out[static_cast<std::size_t>(v)][0] : -1;
        }
        chains.push_back(std::move(pts));
    };
    for (std::size_t v = 0; v < n; ++v) {
        if (interior(static_cast<int>(v))) continue;
        for (int e : out[v]) follow(e);
    }
    for (std::size_t e = 0; e < g.edges.size(); ++e) {  // cycles have no chain start
        if (!g.edges[e].is_link && !used[e]) follow(static_cast<int>(e));
    }
    return chains;
}

std::vector<Boundary> derive_boundaries(const LaneGraph& graph, const BoundaryDerivation& opt) {
    const std::vector<Polyline> chains = way_chains(graph);
    std::vector<Seg> segs;
    for (std::size_t c = 0; c < chains.size(); ++c) {
        for (std::size_t i = 0; i + 1 < chains[c].size(); ++i) {
            const Eigen::Vector2d d = chains[c][i + 1] - chains[c][i];
            if (d.norm() > 1e-9) segs.push_back({chains[c][i], chains[c][i + 1], d.normalized(), static_cast<int>(c)});
        }
    }
    const SegGrid grid(segs, 8.0);
    const double cos_max = std::cos(opt.max_angle_deg * M_PI / 180.0);
    std::vector<Boundary> out;
    for (std::size_t c = 0; c < chains.size(); ++c) {
        const std::vector<Sample> samples = sample_chain(chains[c], opt.sample_step_m);
        for (const double side : {+1.0, -1.0}) {  // left, right of the direction of travel
            Boundary run;
            int run_key = -2;  // -1: outer edge; otherwise the neighbour chain; -3: nothing emitted
            auto flush = [&] {
                if (run.points_local.size() >= 2 && run.length_m() >= opt.min_length_m) out.push_back(run);
                run.points_local.clear();
            };
            for (const Sample& s : samples) {
                const Eigen::Vector2d u = side * Eigen::Vector2d(-s.dir.y(), s.dir.x());
                double best_t = INFINITY;
                const Seg* best = nullptr;
                grid.near(s.p, opt.max_gap_m, [&](const Seg& o) {
                    if (o.chain == static_cast<int>(c) || std::abs(o.dir.dot(s.dir)) < cos_max) return;
                    const double t = ray_hit(s.p, u, o, opt.min_gap_m, opt.max_gap_m);
                    if (t < best_t) best_t = t, best = &o;
                });
                int key = opt.outer_edges || opt.only_outer_edges ? -1 : -3;
                BoundaryType type = BoundaryType::kWhiteSolid;
                Eigen::Vector2d q = s.p + opt.outer_half_width_m * u;
                if (best != nullptr) {
                    // A shared boundary is emitted by the lower-numbered chain of the pair only.
                    key = best->chain > static_cast<int>(c) && !opt.only_outer_edges ? best->chain : -3;
                    type = best->dir.dot(s.dir) > 0.0 ? BoundaryType::kWhiteBroken : BoundaryType::kDoubleYellow;
                    q = s.p + 0.5 * best_t * u;
                }
                if (key != run_key) {
                    flush();
                    run_key = key;
                    run.type = type;
                    run.source_id =
                        "chain " + std::to_string(c) + (side > 0 ? " left " : " right ") + std::to_string(out.size());
                }
                if (key != -3) run.points_local.push_back(q);
            }
            flush();
        }
    }
    return out;
}

geo::LatLon AerialLanesTile::centre_wgs84() const {
    // The source: max_lat = lat + H m / 111111, max_lon = lon + W m / 111111 / cos(lat).
    const double h_m = height_px * m_per_px, w_m = width_px * m_per_px;
    const double lat = corner_sw.lat_deg + 0.5 * h_m / 111111.0;
    return {lat, corner_sw.lon_deg + 0.5 * w_m / 111111.0 / std::cos(corner_sw.lat_deg * M_PI / 180.0)};
}

Eigen::Vector2d AerialLanesTile::pixel_to_m(double col, double row) const {
    return {(col - 0.5 * width_px) * m_per_px, (0.5 * height_px - row) * m_per_px};
}

geo::TileGeometry aerial_tile_geometry(const AerialLanesTile& tile, double col, double row, int size_px,
                                       double gsd_m_per_px) {
    geo::TileGeometry t;
    t.centre_local = tile.pixel_to_m(col, row);
    t.heading_rad = 0.0;
    t.width_px = t.height_px = size_px;
    t.gsd_m_per_px = gsd_m_per_px;
    return t;
}

AerialLanesTile read_aerial_lanes(const std::string& path) {
    AerialLanesTile tile;
    try {
        const nlohmann::json doc = nlohmann::json::parse(read_text_file(path));
        tile.image = doc.value("tile", std::string());
        tile.m_per_px = doc.at("meters_per_pixel").get<double>();
        tile.width_px = doc.at("image_size_px").at(0).get<int>();
        tile.height_px = doc.at("image_size_px").at(1).get<int>();
        tile.corner_sw = {doc.at("corner_lat_lon").at(0).get<double>(), doc.at("corner_lat_lon").at(1).get<double>()};
        tile.lane_graph_length_m = doc.value("lane_graph_length_m", 0.0);
        if (!(tile.m_per_px > 0.0) || tile.width_px <= 0 || tile.height_px <= 0)
            throw Error(path + ": bad meters_per_pixel or image_size_px");
        // Bounds before any geometry is derived (found by tests/fuzz, fuzz_aerial_lanes: a node 70,000 px out at
        // 5 m/px made one 350 km edge, sampled every 0.5 m: 45 s). Real tiles: 512 m a side, nodes within the
        // 128 px annotation border, lane graphs of 7-16 km.
        constexpr double kMaxSide_m = 20000.0, kMaxGraph_m = 2.0e6;
        if (tile.m_per_px * std::max(tile.width_px, tile.height_px) > kMaxSide_m)
            throw Error(path + ": the tile would be " +
                        std::to_string(std::lround(tile.m_per_px * std::max(tile.width_px, tile.height_px))) +
                        " m a side, more than 20 km (bad meters_per_pixel or image_size_px?)");
        const auto& g = doc.at("lane_graph");
        // The source annotated on a canvas with a 128 px border around the image (its create_dataset_for_training
        // subtracts `margin = 128` from every node): image pixel = node - 128. Without it the lanes lie 16 m
        // south-east of the road.
        const double margin = doc.value("annotation_margin_px", kAerialLanesMarginPx);
        for (const auto& p : g.at("nodes_px")) {
            const double col = p.at(0).get<double>() - margin, row = p.at(1).get<double>() - margin;
            // Within one image size around the image: annotations reach a little past its border, not further.
            if (!(col >= -tile.width_px && col <= 2.0 * tile.width_px && row >= -tile.height_px &&
                  row <= 2.0 * tile.height_px))
                throw Error(path + ": lane_graph node " + std::to_string(tile.graph.nodes_m.size()) + " at (" +
                            std::to_string(col) + ", " + std::to_string(row) + ") px lies far outside the " +
                            std::to_string(tile.width_px) + " x " + std::to_string(tile.height_px) + " px image");
            tile.graph.nodes_m.push_back(tile.pixel_to_m(col, row));
        }
        const int n = static_cast<int>(tile.graph.nodes_m.size());
        for (const auto& e : g.at("directed_edges")) {
            LaneGraph::Edge edge{e.at(0).get<int>(), e.at(1).get<int>(), e.at(2).get<std::string>() == "link"};
            if (edge.from < 0 || edge.from >= n || edge.to < 0 || edge.to >= n)
                throw Error(path + ": lane_graph edge refers to a missing node");
            tile.graph.edges.push_back(edge);
        }
        double graph_m = 0.0;
        for (const auto& e : tile.graph.edges)
            graph_m += (tile.graph.nodes_m[e.to] - tile.graph.nodes_m[e.from]).norm();
        if (graph_m > kMaxGraph_m)
            throw Error(path + ": a lane graph of " + std::to_string(std::lround(graph_m / 1000.0)) +
                        " km, more than 2,000 km (corrupt?)");
    } catch (const nlohmann::json::exception& e) { throw Error(path + ": malformed aerial-lanes JSON: " + e.what()); }
    return tile;
}

Map aerial_lanes_map(const AerialLanesTile& tile, const BoundaryDerivation& opt) {
    Map map;
    map.crs = geo::LocalFrame(tile.centre_wgs84()).crs();
    map.source_crs = "aerial-lanes image frame (north-up, metres from the tile centre; approximate georeference)";
    map.boundaries = derive_boundaries(tile.graph, opt);
    for (const Polyline& chain : way_chains(tile.graph)) {
        Lane lane;
        lane.kind = "way";
        lane.centerline_local = chain;
        map.lanes.push_back(std::move(lane));
    }
    return map;
}

}  // namespace host::hdmap
