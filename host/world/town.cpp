// Procedural towns, part 1: the road graph (grid blocks, classes, curves, removed streets, roundabout node).
#include <algorithm>
#include <cmath>
#include <numeric>

#include "host/world/town_detail.h"

namespace host::world {

double Town::road_length_m() const {
    double m = 0;
    for (const CentrelineRoad& r : roads) m += length_m(r.centre_local);
    return m;
}

namespace detail {
namespace {

bool connected(const Layout& l, const std::vector<bool>& removed) {
    std::vector<std::vector<int>> adj(l.nodes.size());
    for (std::size_t e = 0; e < l.edges.size(); ++e)
        if (!removed[e])
            adj[static_cast<std::size_t>(l.edges[e].a)].push_back(l.edges[e].b),
                adj[static_cast<std::size_t>(l.edges[e].b)].push_back(l.edges[e].a);
    std::vector<bool> seen(l.nodes.size(), false);
    std::vector<int> stack{0};
    seen[0] = true;
    while (!stack.empty()) {
        const int v = stack.back();
        stack.pop_back();
        for (int w : adj[static_cast<std::size_t>(v)])
            if (!seen[static_cast<std::size_t>(w)]) seen[static_cast<std::size_t>(w)] = true, stack.push_back(w);
    }
    for (std::size_t v = 0; v < l.nodes.size(); ++v)
        if (!seen[v] && !adj[v].empty()) return false;
    return true;
}

std::vector<int> degrees(const Layout& l, const std::vector<bool>& removed) {
    std::vector<int> deg(l.nodes.size(), 0);
    for (std::size_t e = 0; e < l.edges.size(); ++e)
        if (!removed[e]) ++deg[static_cast<std::size_t>(l.edges[e].a)], ++deg[static_cast<std::size_t>(l.edges[e].b)];
    return deg;
}

// The grid cells of a town's layout that a county joins to its neighbours.
struct Grid {
    int nx = 0, ny = 0, main_row = 0, main_col = 0;
    int id(int i, int j) const { return j * nx + i; }
};

// One town: a jittered grid centred on the origin.
Layout make_town_layout(const TownConfig& cfg, Rng& rng, Grid& grid) {
    const double block = 0.5 * (cfg.block_min_m + cfg.block_max_m);
    // The smallest grid whose streets (less the removed ones) reach the target length.
    int nx = 2, ny = 2;
    auto estimate = [&] { return ((nx - 1) * ny + nx * (ny - 1)) * block * (1.0 - cfg.removed_edge_share); };
    while (estimate() < cfg.target_road_length_m) (nx <= ny ? nx : ny) += 1;
    std::vector<double> xs{0.0}, ys{0.0};
    for (int i = 1; i < nx; ++i) xs.push_back(xs.back() + rng.uniform(cfg.block_min_m, cfg.block_max_m));
    for (int j = 1; j < ny; ++j) ys.push_back(ys.back() + rng.uniform(cfg.block_min_m, cfg.block_max_m));
    Layout l;
    const double cx = 0.5 * xs.back(), cy = 0.5 * ys.back();
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i)
            l.nodes.emplace_back(xs[static_cast<std::size_t>(i)] - cx + rng.uniform(-8, 8),
                                 ys[static_cast<std::size_t>(j)] - cy + rng.uniform(-8, 8));
    auto id = [&](int i, int j) { return j * nx + i; };
    const int main_row = ny / 2, main_col = nx / 2;
    grid = Grid{nx, ny, main_row, main_col};
    const bool big = nx * ny >= 9;
    auto make = [&](int a, int b, bool row, int line) {
        GraphEdge e;
        e.a = a, e.b = b;
        e.lane_width_m = rng.uniform(cfg.lane_width_min_m, cfg.lane_width_max_m);
        if (big && row && line == main_row) {  // the main road: 2-4 lanes each way, primary
            e.lanes_forward = e.lanes_backward = nx * ny >= 16 ? rng.uniform_int(3, 4) : 2;
            e.highway = e.lanes_forward >= 3 ? "primary" : "secondary";
            e.bend = rng.uniform(0, 0.02);
        } else if (big && !row && line == main_col) {  // the cross road: 2 lanes each way
            e.lanes_forward = e.lanes_backward = 2;
            e.highway = "secondary";
            e.bend = rng.uniform(0, 0.04);
        } else {
            const double r = rng.uniform();
            if (r < 0.22) {  // one-way streets with one or two lanes
                e.oneway = true;
                e.lanes_forward = rng.chance(0.5) ? 1 : 2;
                e.lanes_backward = 0;
                e.highway = e.lanes_forward == 2 ? "tertiary" : "residential";
            } else if (r < 0.35) {
                e.lanes_forward = e.lanes_backward = 2;
                e.highway = "tertiary";
            } else {
                e.highway = "residential";
            }
            e.bend = rng.chance(0.55) ? rng.uniform(0.04, 0.13) * rng.sign() : 0.0;
            e.bend_kind = rng.chance(0.3) ? 1 : 0;
        }
        const bool one_lane_each_way = !e.oneway && e.lanes_forward == 1 && e.lanes_backward == 1;
        if (one_lane_each_way) {
            // Its own stream, so that the rest of a seed's town is what it was before centre lines varied.
            Rng cl(hash_seed(cfg.seed, {211, l.edges.size()}));
            const double u = cl.uniform();
            if (u < cfg.broken_yellow_share)
                e.centre_line = hdmap::BoundaryType::kYellowBroken;
            else if (u < cfg.broken_yellow_share + cfg.solid_yellow_share)
                e.centre_line = hdmap::BoundaryType::kYellowSolid;
        }
        {
            Rng el(hash_seed(cfg.seed, {212, l.edges.size()}));  // its own stream, as the centre lines'
            if (!el.chance(cfg.edge_line_share)) e.edge_line = hdmap::BoundaryType::kCurb;
        }
        if (one_lane_each_way) {
            Rng um(hash_seed(cfg.seed, {213, l.edges.size()}));  // its own stream, as the edge lines'
            if (um.chance(cfg.unmarked_share))
                e.centre_line = hdmap::BoundaryType::kNone, e.edge_line = hdmap::BoundaryType::kCurb;
        }
        if (!e.oneway && e.centre_line != hdmap::BoundaryType::kNone) {
            Rng ct(hash_seed(cfg.seed, {214, l.edges.size()}));  // its own stream, as the unmarked streets'
            if (ct.chance(cfg.cycle_track_share)) {
                e.cycle_track_side = ct.chance(0.5) ? -1 : 1;
                e.cycle_lane_width_m = ct.uniform(cfg.cycle_lane_width_min_m, cfg.cycle_lane_width_max_m);
            }
        }
        l.edges.push_back(e);
    };
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i + 1 < nx; ++i) make(id(i, j), id(i + 1, j), true, j);
    for (int i = 0; i < nx; ++i)
        for (int j = 0; j + 1 < ny; ++j) make(id(i, j), id(i, j + 1), false, i);

    // Leave streets out (never the main roads): T-junctions, corners and dead ends, keeping one network.
    std::vector<bool> removed(l.edges.size(), false);
    const int to_remove = static_cast<int>(std::lround(cfg.removed_edge_share * static_cast<double>(l.edges.size())));
    int dead_ends = 0;
    for (int tries = 0, done = 0; done < to_remove && tries < 50 * to_remove; ++tries) {
        const auto e = static_cast<std::size_t>(rng.uniform_int(0, static_cast<int>(l.edges.size()) - 1));
        if (removed[e] || l.edges[e].highway == "primary" || l.edges[e].highway == "secondary") continue;
        removed[e] = true;
        const std::vector<int> deg = degrees(l, removed);
        const int ends = static_cast<int>(std::count(deg.begin(), deg.end(), 1));
        const bool isolated =
            deg[static_cast<std::size_t>(l.edges[e].a)] == 0 || deg[static_cast<std::size_t>(l.edges[e].b)] == 0;
        if (isolated || ends > 2 || !connected(l, removed)) {
            removed[e] = false;
            continue;
        }
        dead_ends = ends;
        ++done;
    }
    (void)dead_ends;
    std::vector<GraphEdge> kept;
    for (std::size_t e = 0; e < l.edges.size(); ++e)
        if (!removed[e]) kept.push_back(l.edges[e]);
    l.edges = std::move(kept);
    std::vector<int> deg(l.nodes.size(), 0);
    for (const GraphEdge& e : l.edges) ++deg[static_cast<std::size_t>(e.a)], ++deg[static_cast<std::size_t>(e.b)];
    // A dead end is a two-way street with a turning circle.
    for (GraphEdge& e : l.edges)
        if (e.oneway && (deg[static_cast<std::size_t>(e.a)] == 1 || deg[static_cast<std::size_t>(e.b)] == 1))
            e.oneway = false, e.lanes_forward = e.lanes_backward = 1, e.highway = "residential";
    // One-way streets run either way along their node order.
    for (GraphEdge& e : l.edges)
        if (e.oneway && rng.chance(0.5)) std::swap(e.a, e.b);

    // The roundabout: an inner junction of four streets, off the main road where possible.
    if (cfg.roundabout) {
        int best = -1;
        for (int j = 1; j + 1 < ny; ++j)
            for (int i = 1; i + 1 < nx; ++i) {
                const int v = id(i, j);
                if (deg[static_cast<std::size_t>(v)] < 3) continue;
                if (best < 0 || (j != main_row && i != main_col)) best = v;
            }
        if (best >= 0) l.roundabout_nodes.push_back(best);
    }
    // A lane added and dropped again on the longest main-road street.
    if (cfg.lane_taper) {
        int best = -1;
        double best_len = 130.0;
        for (std::size_t e = 0; e < l.edges.size(); ++e) {
            const GraphEdge& g = l.edges[e];
            const double len = (l.nodes[static_cast<std::size_t>(g.a)] - l.nodes[static_cast<std::size_t>(g.b)]).norm();
            if (g.oneway || l.is_roundabout(g.a) || l.is_roundabout(g.b) || len <= best_len) continue;
            if (g.highway == "primary" || g.highway == "secondary" || best < 0)
                best = static_cast<int>(e), best_len = len;
        }
        if (best >= 0) {
            GraphEdge& e = l.edges[static_cast<std::size_t>(best)];
            e.taper = true;
            e.cycle_track_side = 0;  // the taper widens the forward side: no cycle track beside it
        }
    }
    return l;
}

// A county: towns of county_town_m each on a grid of rows and columns, their main roads joined across the gaps
// between them by 2+2 secondary roads. Every town keeps its own boundary, roundabout and taper, so the road
// network's make-up per km (and what a lane graph's neighbourhood holds) is the same at every size: the cost
// curve's regions differ in size only (docs/design/world.md "Counties").
Layout make_county_layout(const TownConfig& cfg, Rng& rng) {
    const int towns = std::max(1, static_cast<int>(std::lround(cfg.target_road_length_m / cfg.county_town_m)));
    const int cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(towns))));
    const int rows = (towns + cols - 1) / cols;
    std::vector<Layout> parts;
    std::vector<Grid> grids(static_cast<std::size_t>(towns));
    for (int t = 0; t < towns; ++t) {
        TownConfig tc = cfg;
        tc.target_road_length_m = cfg.county_town_m;
        tc.county_town_m = 0;
        // Town 0 is the seed's own town (a county of one town is that town); the others have seeds of their own.
        if (t > 0) tc.seed = hash_seed(cfg.seed, {103, static_cast<std::uint64_t>(t)});
        Rng own(hash_seed(tc.seed, {101}));
        parts.push_back(make_town_layout(tc, t == 0 ? rng : own, grids[static_cast<std::size_t>(t)]));
    }
    // One pitch for all: the widest town plus the gap, so that no two towns overlap.
    double span_x = 0, span_y = 0;
    for (const Layout& p : parts) {
        double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
        for (const Eigen::Vector2d& n : p.nodes)
            x0 = std::min(x0, n.x()), x1 = std::max(x1, n.x()), y0 = std::min(y0, n.y()), y1 = std::max(y1, n.y());
        span_x = std::max(span_x, x1 - x0), span_y = std::max(span_y, y1 - y0);
    }
    const double pitch_x = span_x + cfg.county_gap_m, pitch_y = span_y + cfg.county_gap_m;
    Layout l;
    std::vector<int> base(static_cast<std::size_t>(towns));
    for (int t = 0; t < towns; ++t) {
        const Layout& p = parts[static_cast<std::size_t>(t)];
        const int c = t % cols, r = t / cols;
        const Eigen::Vector2d at((c - 0.5 * (cols - 1)) * pitch_x, (r - 0.5 * (rows - 1)) * pitch_y);
        const int b = static_cast<int>(l.nodes.size());
        base[static_cast<std::size_t>(t)] = b;
        for (const Eigen::Vector2d& n : p.nodes) l.nodes.push_back(n + at);
        for (GraphEdge e : p.edges) {
            e.a += b, e.b += b;
            l.edges.push_back(e);
        }
        for (int v : p.roundabout_nodes) l.roundabout_nodes.push_back(v + b);
    }
    // The roads between towns: the main row's east end to the next town's west end, the main column's north end
    // to the town above's south end.
    std::uint64_t k = 0;
    auto join = [&](int a, int b) {
        Rng jr(hash_seed(cfg.seed, {104, k++}));
        GraphEdge e;
        e.a = a, e.b = b;
        e.lanes_forward = e.lanes_backward = 2;
        e.highway = "secondary";
        e.lane_width_m = jr.uniform(cfg.lane_width_min_m, cfg.lane_width_max_m);
        e.bend = jr.uniform(0, 0.04);
        l.edges.push_back(e);
    };
    for (int t = 0; t < towns; ++t) {
        const Grid& g = grids[static_cast<std::size_t>(t)];
        const int b = base[static_cast<std::size_t>(t)];
        const int c = t % cols;
        if (c + 1 < cols && t + 1 < towns) {
            const Grid& h = grids[static_cast<std::size_t>(t + 1)];
            join(b + g.id(g.nx - 1, g.main_row), base[static_cast<std::size_t>(t + 1)] + h.id(0, h.main_row));
        }
        if (t + cols < towns) {
            const Grid& h = grids[static_cast<std::size_t>(t + cols)];
            join(b + g.id(g.main_col, g.ny - 1), base[static_cast<std::size_t>(t + cols)] + h.id(h.main_col, 0));
        }
    }
    return l;
}

}  // namespace

Layout make_layout(const TownConfig& cfg, Rng& rng) {
    if (cfg.county_town_m > 0 && cfg.target_road_length_m > 1.5 * cfg.county_town_m)
        return make_county_layout(cfg, rng);
    Grid grid;
    return make_town_layout(cfg, rng, grid);
}

}  // namespace detail

Town generate_town(const TownConfig& cfg) {
    if (!(cfg.target_road_length_m > 0)) throw Error("town: target_road_length_m must be positive");
    if (cfg.target_road_length_m > 500000) throw Error("town: target_road_length_m above 500 km is not supported");
    if (!(cfg.county_town_m == 0 || (cfg.county_town_m >= 1000 && cfg.county_town_m <= cfg.target_road_length_m)))
        throw Error("town: county_town_m must be 0 (one town) or between 1 km and the target road length");
    if (!(cfg.county_gap_m >= 50 && cfg.county_gap_m <= 5000)) throw Error("town: county_gap_m must be in [50, 5000]");
    if (!(cfg.broken_yellow_share >= 0 && cfg.solid_yellow_share >= 0 &&
          cfg.broken_yellow_share + cfg.solid_yellow_share <= 1))
        throw Error("town: centre-line shares must be >= 0 and sum to at most 1");
    if (!(cfg.edge_line_share >= 0 && cfg.edge_line_share <= 1)) throw Error("town: edge_line_share must be in [0, 1]");
    if (!(cfg.unmarked_share >= 0 && cfg.unmarked_share <= 1)) throw Error("town: unmarked_share must be in [0, 1]");
    if (!(cfg.cycle_track_share >= 0 && cfg.cycle_track_share <= 1))
        throw Error("town: cycle_track_share must be in [0, 1]");
    if (!(cfg.cycle_lane_width_min_m >= 0.8 && cfg.cycle_lane_width_max_m >= cfg.cycle_lane_width_min_m &&
          cfg.cycle_lane_width_max_m <= 3))
        throw Error(
            "town: cycle lane widths must satisfy 0.8 <= cycle_lane_width_min_m <= cycle_lane_width_max_m <= 3");
    if (!(cfg.block_min_m >= 40 && cfg.block_max_m >= cfg.block_min_m))
        throw Error("town: block lengths must satisfy 40 <= block_min_m <= block_max_m");
    if (!(cfg.lane_width_min_m >= 2.5 && cfg.lane_width_max_m >= cfg.lane_width_min_m && cfg.lane_width_max_m <= 5))
        throw Error("town: lane widths must satisfy 2.5 <= lane_width_min_m <= lane_width_max_m <= 5");
    Rng rng(hash_seed(cfg.seed, {101}));
    const detail::Layout layout = detail::make_layout(cfg, rng);
    Town town = detail::build_town(layout, cfg, rng);
    town.map.crs = geo::LocalFrame(cfg.origin).crs();
    town.map.source_crs = "procedural town (host/world), local transverse Mercator at the configured origin";
    return town;
}

}  // namespace host::world
