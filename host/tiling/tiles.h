#pragma once
// Where the network's tiles go (centres along each road, orientation) and the road-shape fit inside a tile.
// See docs/design/inputs-osm-tiling.md "Tile placement", "Orientation" and "Road-shape fit".
#include "host/geo/tile.h"
#include "host/tiling/road_network.h"

#include <Eigen/Core>

#include <cstddef>
#include <span>
#include <vector>

namespace host::tiling {

enum class Orientation {
    kRoadAligned,  // heading_rad = the road's local heading: the road runs along +u (left to right)
    kNorthUp,      // heading_rad = 0: +u east, image up north (how map tiles are served)
};

struct TilingConfig {
    // Distance between tile centres along a road. 8 m, chosen by measurement (docs/benchmarks/tiling.md "Tile
    // stride along roads"): on oracle lane images map quality is flat from 1 m (the paper's) to 16 m; 8 m costs 13 %
    // of the paper's tiles and still gives every road point ~8 views for the mapper to average network errors.
    double stride_m = 8.0;
    Orientation orientation = Orientation::kRoadAligned;
    // The road heading at a centre is the direction of the chord from s - w to s + w (clamped to the road),
    // which follows the road's course over a car length or two instead of one OSM segment.
    double heading_half_window_m = 8.0;
    int tile_px = 256;           // square tiles, the network's input size
    double gsd_m_per_px = 0.25;  // 256 px x 0.25 m = the paper's 64 m tile
};

struct TileSpec {
    std::size_t road = 0;           // index into RoadNetwork::roads
    double s_m = 0.0;               // arc length of the centre along that road
    double road_heading_rad = 0.0;  // the road's heading at the centre (also in north-up tiles)
    geo::TileGeometry geometry;
};

// Tile centres at s_k = offset + k * stride_m, k = 0 .. n-1 with n = floor(L / stride_m) + 1 and the run
// centred on the road (offset = (L - (n-1) * stride_m) / 2), so a road shorter than the stride gets one tile at
// its middle. Roads in order, tiles along each road: a deterministic order.
std::vector<TileSpec> place_tiles(const RoadNetwork& network, const TilingConfig& config);

// The road heading at arc length s_m (counter-clockwise from +x east), as TilingConfig describes.
double road_heading_rad(const LocalRoad& road, double s_m, double half_window_m);

// The road-shape fit: y = c0 + c1 x + c2 x^2 in the tile frame, with x along +u and y along image up, both in
// units of the tile half-size (x = 1 at the right edge), so the coefficients are O(1).
struct RoadFit {
    Eigen::Vector3d coeffs = Eigen::Vector3d::Zero();  // c0, c1, c2
    int degree = -1;  // 2 normally; 1 or 0 when the points do not determine a quadratic; -1 no points
    int num_points = 0;
    double rms_residual = 0.0;  // normalized units, as the coefficients
    // The points span less in x than in y: y(x) describes the road badly (a north-up tile of a north-south
    // road; in a road-aligned tile only a road that turns by ~90 degrees or more inside the tile).
    bool steep = false;
};

// Least squares over points already in normalized tile coordinates. Lowers the degree when the x-spread is too
// small to determine it (see the design note): x-span < 1e-6 -> constant, fewer than 3 points or x-span < 0.1
// -> line.
RoadFit fit_quadratic(std::span<const Eigen::Vector2d> points_norm);

// The fit for one tile: the 1 m samples of the tile's own road that form the connected run through the tile
// centre and lie inside the tile square (other roads at a junction, and parts of the same road that leave and
// re-enter the tile, are left out), expressed in normalized tile coordinates.
RoadFit fit_road_shape(const LocalRoad& road, const TileSpec& tile);

}  // namespace host::tiling
