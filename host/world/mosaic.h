#pragma once
// A north-up imagery mosaic of a whole region, rendered block by block, and its GeoTIFF.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>

#include "host/geo/geo.h"
#include "host/world/render.h"

namespace host::world {

struct MosaicConfig {
    double gsd_m_per_px = 0.25;
    int block_px = 512;   // rendered per call (blocks share the world-anchored textures, so they join seamlessly)
    int num_threads = 0;  // 0: all cores
    // One imaging condition for the whole mosaic (a single acquisition); no shift, no per-block JPEG.
    TileVariation variation = {{1.0f, 1.0f, 1.0f}, 1.0, 4.0, 0.45, 2.0, 0, {0.0, 0.0}};
};

struct RenderedMosaic {
    cv::Mat rgb;                                               // CV_8UC3, R, G, B; row 0 north
    Eigen::Vector2d top_left_local = Eigen::Vector2d::Zero();  // the corner of pixel (0, 0), local metres
    double gsd_m_per_px = 0.25;
};

// The rectangle [lo, hi] (local metres, grown to whole pixels).
RenderedMosaic render_mosaic(const AerialRenderer& renderer, const Eigen::Vector2d& lo_local,
                             const Eigen::Vector2d& hi_local, const MosaicConfig& config = {});

// A GeoTIFF in the region's local transverse Mercator (crs.proj_string()), JPEG-compressed like real
// orthophotos (quality 88), with overviews; GeoTiffSource reads it back.
void write_mosaic_geotiff(const RenderedMosaic& mosaic, const geo::Crs& crs, const std::string& path,
                          int jpeg_quality = 88);

}  // namespace host::world
