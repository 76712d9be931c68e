#pragma once
// Lane-boundary labels for the real aerial tiles of ../shared/data/aerial-lanes, whose ground truth is a
// directed lane-centreline graph, not markings. The derivation (docs/design/hdmap.md "Aerial-lanes labels"):
// between same-direction neighbours a white broken line, between opposite directions a yellow (double) line,
// at the outer edges a white solid line, nothing inside intersections (the graph's "link" lanes).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "host/geo/geo.h"
#include "host/geo/tile.h"
#include "host/hdmap/map.h"

namespace host::hdmap {

// A directed centreline graph in a metric, north-up frame (x east, y north, metres).
struct LaneGraph {
    struct Edge {
        int from = 0, to = 0;
        bool is_link = false;  // a turning lane inside an intersection
    };
    std::vector<Eigen::Vector2d> nodes_m;
    std::vector<Edge> edges;
};

struct AerialLanesTile {
    std::string image;      // file name of the JPEG next to the JSON
    geo::LatLon corner_sw;  // the source's south-west corner
    double m_per_px = 0.125;
    int width_px = 0, height_px = 0;
    LaneGraph graph;  // frame: metres from the tile centre, x east, y north (pixel-exact)
    double lane_graph_length_m = 0.0;

    // The WGS84 of the tile centre by the source's own approximation (111111 m per degree).
    geo::LatLon centre_wgs84() const;
    // Image pixel (col, row; continuous, (0,0) the top-left corner) <-> the graph's metric frame.
    Eigen::Vector2d pixel_to_m(double col, double row) const;
};

// Chains of "way" edges (links skipped): maximal paths through nodes with exactly one way edge in and one out;
// cycles become one chain each.
std::vector<std::vector<Eigen::Vector2d>> way_chains(const LaneGraph& g);

// The source's nodes_px are on its annotation canvas, 128 px wider than the image on every side
// (LaneExtraction code/prepareDataset/create_dataset_for_training.py: `margin = 128`); a JSON key
// "annotation_margin_px" overrides it.
inline constexpr double kAerialLanesMarginPx = 128.0;

// Reads sat_N_lanes.json; hdmap::Error naming the file on bad input.
AerialLanesTile read_aerial_lanes(const std::string& path);

struct BoundaryDerivation {
    double sample_step_m = 0.5;        // spacing of the lateral probes along each lane
    double min_gap_m = 1.5;            // neighbours closer than this are the same lane drawn twice (ignored)
    double max_gap_m = 5.5;            // farther than this there is no adjacent lane (a median, a kerb)
    double max_angle_deg = 30.0;       // a neighbour must run (anti)parallel within this angle
    double outer_half_width_m = 1.75;  // an outer edge lies half a lane (3.5 m) beside the centre line
    double min_length_m = 1.0;         // shorter boundary runs are dropped (noise at lane ends)
    // The outer edge of the outermost lane, labelled white solid: where the road has only a kerb (parking lanes,
    // most downtown streets) nothing is painted there, so training sets may leave them out (docs/MODEL.md).
    bool outer_edges = true;
    // Only the outer edges (every other boundary left out): what `outer_edges = false` drops. Datasets rasterize
    // these into an ignore mask (sio-world dataset --aerial-outer-edges ignore, docs/design/training.md).
    bool only_outer_edges = false;
};

// The derived boundaries in the graph's frame: white broken / double yellow / white solid; links give none.
std::vector<Boundary> derive_boundaries(const LaneGraph& graph, const BoundaryDerivation& opt = {});

// A Map of a tile: boundaries in a local frame centred on the tile centre (crs.origin = centre_wgs84()) whose
// axes are the image's (pixel-exact: TileGeometry over this frame matches the JPEG's pixels).
Map aerial_lanes_map(const AerialLanesTile& tile, const BoundaryDerivation& opt = {});

// The north-up network tile of that frame centred on image pixel (col, row), size_px square at gsd_m_per_px
// (the paper's 0.25 m/px is 2 image pixels per tile pixel).
geo::TileGeometry aerial_tile_geometry(const AerialLanesTile& tile, double col, double row, int size_px = 256,
                                       double gsd_m_per_px = 0.25);

}  // namespace host::hdmap
