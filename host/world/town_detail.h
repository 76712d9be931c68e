#pragma once
// Internal to host/world: the town generator's intermediate road graph.
#include <algorithm>
#include <string>
#include <vector>

#include "host/world/town.h"

namespace host::world::detail {

struct GraphEdge {
    int a = 0, b = 0;  // node indices
    int lanes_forward = 1, lanes_backward = 1;
    bool oneway = false, taper = false;
    std::string highway = "residential";
    double lane_width_m = 3.3;
    double bend = 0.0;  // lateral amplitude of the curve as a share of the length
    int bend_kind = 0;  // 0: one arc (sin pi t), 1: an S (sin 2 pi t)
    hdmap::BoundaryType centre_line = hdmap::BoundaryType::kDoubleYellow;  // two-way streets
    hdmap::BoundaryType edge_line = hdmap::BoundaryType::kWhiteSolid;      // outer lane edges: kWhiteSolid or kCurb
    // A two-way cycle track beyond the outer edge of one side: 0 none, -1 the forward side (right of the centre
    // line), +1 the backward side; each of its two bike lanes cycle_lane_width_m wide.
    int cycle_track_side = 0;
    double cycle_lane_width_m = 1.5;
    double cycle_track_width_m() const { return cycle_track_side == 0 ? 0.0 : 2 * cycle_lane_width_m; }
    // A two-way street's half width beside its wider side, cycle track included (the taper not).
    double two_way_half_width_m() const {
        return std::max(lanes_forward, lanes_backward) * lane_width_m + cycle_track_width_m();
    }
};

struct Layout {
    std::vector<Eigen::Vector2d> nodes;
    std::vector<GraphEdge> edges;
    std::vector<int> roundabout_nodes;  // one per town (none on grids smaller than 3 x 3)
    bool is_roundabout(int v) const {
        return std::find(roundabout_nodes.begin(), roundabout_nodes.end(), v) != roundabout_nodes.end();
    }
};

Layout make_layout(const TownConfig& cfg, Rng& rng);
// The HD map, OSM roads and surfaces of a layout.
Town build_town(const Layout& layout, const TownConfig& cfg, Rng& rng);

}  // namespace host::world::detail
