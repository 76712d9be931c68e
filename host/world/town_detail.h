#pragma once
// Internal to host/world: the town generator's intermediate road graph.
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
    double bend = 0.0;   // lateral amplitude of the curve as a share of the length
    int bend_kind = 0;   // 0: one arc (sin pi t), 1: an S (sin 2 pi t)
    hdmap::BoundaryType centre_line = hdmap::BoundaryType::kDoubleYellow;  // two-way streets
    hdmap::BoundaryType edge_line = hdmap::BoundaryType::kWhiteSolid;      // outer lane edges: kWhiteSolid or kCurb
};

struct Layout {
    std::vector<Eigen::Vector2d> nodes;
    std::vector<GraphEdge> edges;
    int roundabout_node = -1;
};

Layout make_layout(const TownConfig& cfg, Rng& rng);
// The HD map, OSM roads and surfaces of a layout.
Town build_town(const Layout& layout, const TownConfig& cfg, Rng& rng);

}  // namespace host::world::detail
