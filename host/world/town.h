#pragma once
// Procedural towns: a seeded road network (grid blocks with curves, T- and X-junctions, a roundabout, a lane
// added and dropped, cul-de-sacs with turning circles) and its lane-level HD map. See docs/design/world.md
// "Towns".
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "host/geo/geo.h"
#include "host/hdmap/map.h"
#include "host/world/polyline.h"
#include "host/world/road.h"
#include "host/world/scene.h"

namespace host::world {

struct TownConfig {
    std::uint64_t seed = 1;
    double target_road_length_m = 3000.0;  // about this much road centreline (one block: ~400 m)
    geo::LatLon origin{49.0069, 8.4037};   // the local frame's origin (the town's centre)
    // A county instead of one town: when > 0 and the target is more than 1.5 times it, towns of about this much
    // road each (seeds of their own; the first is the seed's own town) on a grid, county_gap_m apart, their main
    // roads joined by 2+2 roads. One large grid has a smaller share of edge streets and so denser neighbourhoods
    // per km than a small one; a county keeps the make-up per km the same at every size (the cost curve).
    double county_town_m = 0.0;
    double county_gap_m = 200.0;
    double block_min_m = 90.0, block_max_m = 150.0;
    double lane_width_min_m = 3.0, lane_width_max_m = 3.6;
    double removed_edge_share = 0.15;  // grid streets left out: T-junctions and dead ends
    bool roundabout = true;            // at an inner junction (needs a 3 x 3 grid or larger)
    bool lane_taper = true;            // a lane added and dropped on the main road (a split and a merge)
    bool cul_de_sacs = true;           // dead ends end in a turning circle (a U-turn area)
    // Centre lines of two-way streets with one lane each way (US patterns): these shares are a single broken
    // yellow (passing allowed) and a single solid yellow; the rest double solid yellow. Wider streets keep the
    // double yellow. Default 0 / 0: the towns the shipped model was trained on (the session-7 experiment with
    // 0.35 / 0.15, docs/MODEL.md, did not beat it).
    double broken_yellow_share = 0.0, solid_yellow_share = 0.0;
    // Share of streets whose outer lane edges are painted white solid lines; the others end at a bare kerb
    // (BoundaryType::kCurb: asphalt to the edge, no paint, no label), as many US urban streets do. Default 1:
    // the towns the shipped model was trained on.
    double edge_line_share = 1.0;
    // Share of the two-way streets with one lane each way that carry no paint at all (no centre line, bare
    // kerbs): residential streets of many US towns, and of the real maps (Argoverse 2 marks them NONE). Default
    // 0: the towns the shipped model was trained on. Drawn after edge_line_share, from a stream of its own.
    double unmarked_share = 0.0;
    // Share of the painted two-way streets (not the one with the lane taper) with a two-way cycle track along
    // one side, inside the kerb: beyond the street's outer edge line (white solid on that side) two bike lanes of
    // cycle_lane_width_m, one each way, divided by a broken yellow line (two-way bikeways are divided by yellow,
    // MUTCD Part 9), and a white solid outer edge. Their lanes have kind "biking" (OpenDRIVE's name) and, as the
    // real maps' roads are derived from every lane of the lane graph, the street's OSM way counts them in its
    // lane counts (one more each way). Default 0: the towns the shipped model was trained on. Drawn after
    // unmarked_share, from a stream of its own.
    double cycle_track_share = 0.0;
    double cycle_lane_width_min_m = 1.3, cycle_lane_width_max_m = 1.8;
};

struct Town {
    hdmap::Map map;  // boundaries typed; lanes with sides, centre lines and successors (junction lanes: kNone)
    std::vector<CentrelineRoad> roads;       // the true centre lines, one per OSM way
    std::vector<Eigen::Vector2d> junctions;  // shared end points of the roads
    std::vector<Polygon> extra_surface;      // junction pads and turning circles (the renderer's asphalt)
    double road_length_m() const;
};

// Throws Error for a configuration that cannot be built (non-positive length, inverted ranges).
Town generate_town(const TownConfig& config);

}  // namespace host::world
