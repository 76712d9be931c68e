#pragma once
// Tile rasters: the road mask from OSM geometry, the crop of a tile from a north-up mosaic, and the prepared
// (masked) network input. See docs/design/inputs-osm-tiling.md "Road mask" and "Crop".
#include "host/geo/tile.h"
#include "host/tiling/road_network.h"
#include "host/tiling/tiles.h"

#include <opencv2/core.hpp>

#include <array>
#include <cstddef>

namespace host::tiling {

struct MaskConfig {
    // Added on each side of the carriageway: OSM centrelines are often off by a metre or two, and the outer
    // edge lines sit on the carriageway's border. Provisional until measured against labelled tiles.
    double margin_m = 1.5;
};

// The road mask of a tile: CV_8UC1, tile_px x tile_px, 255 on road pixels, 0 elsewhere. Every road of the
// network near the tile is drawn as a band of width (width_m + 2 margin_m) with round joints and ends.
cv::Mat render_road_mask(const RoadNetwork& network, const geo::TileGeometry& tile, const MaskConfig& config);
// The same into an existing CV_8UC1 image of the tile's size (cleared first); no allocation when it fits.
void render_road_mask(const RoadNetwork& network, const geo::TileGeometry& tile, const MaskConfig& config,
                      cv::Mat& mask);

// An in-memory north-up image of the region: column index grows east, row index grows south (image y down,
// north up). top_left_local is the local (x east, y north) position of the top-left CORNER of pixel (0, 0).
struct Mosaic {
    cv::Mat image;  // CV_8UC3 RGB in the product; crop_tile accepts any type warpAffine does
    Eigen::Vector2d top_left_local = Eigen::Vector2d::Zero();
    double gsd_m_per_px = 0.25;

    // Continuous mosaic pixel coordinates (corner convention of host/geo/tile.h) of a local point.
    Eigen::Vector2d local_to_pixel(const Eigen::Vector2d& p_local) const {
        return {(p_local.x() - top_left_local.x()) / gsd_m_per_px, (top_left_local.y() - p_local.y()) / gsd_m_per_px};
    }
};

// The 2x3 matrix that cv::warpAffine (with WARP_INVERSE_MAP) uses to sample the tile from the mosaic: it maps
// the tile pixel index (col, row) to the mosaic index position (both with pixel centres at integers).
cv::Matx23d tile_to_mosaic_affine(const geo::TileGeometry& tile, const Mosaic& mosaic);

// Crops and resamples (bilinear) the tile from the mosaic into `out` (tile size, the mosaic's type). Pixels
// beyond the mosaic are 0. Returns whether the whole tile lies inside the mosaic.
bool crop_tile(const Mosaic& mosaic, const geo::TileGeometry& tile, cv::Mat& out);

// One network input.
struct PreparedTile {
    std::size_t index = 0;  // position in the tile list
    TileSpec spec;
    cv::Mat image;  // CV_8UC3 RGB, HWC, continuous, non-road pixels 0
    cv::Mat mask;   // CV_8UC1, 255 road
    RoadFit fit;
    std::array<float, 3> coeffs{};  // fit.coeffs as the network consumes them
    bool imagery_complete = false;  // false when part of the tile lies outside the mosaic (those pixels are 0)
};

// Prepares tiles (crop + resample + mask + road fit) from one mosaic. Holds references: the network and the
// mosaic must outlive it. prepare() is const and thread-safe.
class TilePreparer {
public:
    TilePreparer(const RoadNetwork& network, const Mosaic& mosaic, MaskConfig mask = {});
    // Fills `out`, reusing its image and mask buffers when they already have the tile's size: page faults on
    // fresh 256 KiB buffers cost as much as the crop itself, so steady-state preparation allocates nothing.
    void prepare(const TileSpec& spec, std::size_t index, PreparedTile& out) const;
    PreparedTile prepare(const TileSpec& spec, std::size_t index = 0) const;

private:
    const RoadNetwork& network_;
    const Mosaic& mosaic_;
    MaskConfig mask_;
};

}  // namespace host::tiling
