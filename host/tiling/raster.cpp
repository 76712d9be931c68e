#include "host/tiling/raster.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdint>
#include <sstream>

namespace host::tiling {
namespace {

// OpenCV drawing takes fixed-point coordinates with this many fractional bits: 1/16 px keeps band edges
// within a sixteenth of a pixel of the true width.
constexpr int kShift = 4;
constexpr double kOne = 1 << kShift;

cv::Point fixed(const Eigen::Vector2d& px) {
    // OpenCV puts pixel (i, j)'s centre at integer (i, j); host/geo/tile.h puts it at (i + 0.5, j + 0.5).
    return {static_cast<int>(std::lround((px.x() - 0.5) * kOne)), static_cast<int>(std::lround((px.y() - 0.5) * kOne))};
}

}  // namespace

void render_road_mask(const RoadNetwork& network, const geo::TileGeometry& tile, const MaskConfig& config,
                      cv::Mat& mask) {
    mask.create(tile.height_px, tile.width_px, CV_8UC1);
    mask.setTo(0);
    // The tile's axis-aligned box in the local frame (a rotated tile's corners).
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = Eigen::Vector2d::Constant(-1e300);
    for (const auto& [u, v] : {std::pair{0.0, 0.0},
                               {1.0 * tile.width_px, 0.0},
                               {0.0, 1.0 * tile.height_px},
                               {1.0 * tile.width_px, 1.0 * tile.height_px}}) {
        const Eigen::Vector2d p = tile.pixel_to_local(u, v);
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    const double limit_px = 4.0 * (tile.width_px + tile.height_px);  // keeps fixed-point coordinates in range
    for (const auto& ref : network.index.query(lo, hi)) {
        const LocalRoad& road = network.roads[ref.road];
        // OpenCV fills every pixel whose centre is within half a pixel of the rounded outline, i.e. one pixel
        // more per band than the true coverage; drawing half a pixel thinner makes a pixel road exactly when its
        // centre lies within the band.
        const double half_px = 0.5 * (road.width_m + 2.0 * config.margin_m) / tile.gsd_m_per_px - 0.5;
        if (!(half_px > 0.0)) continue;
        const Eigen::Vector2d a = tile.local_to_pixel(road.points_local[ref.segment]);
        const Eigen::Vector2d b = tile.local_to_pixel(road.points_local[ref.segment + 1]);
        if (a.cwiseAbs().maxCoeff() > limit_px || b.cwiseAbs().maxCoeff() > limit_px) {
            continue;  // cannot happen for segments the index returns unless a segment is kilometres long
        }
        const Eigen::Vector2d d = b - a;
        const double len = d.norm();
        if (len > 1e-9) {
            const Eigen::Vector2d n = Eigen::Vector2d(-d.y(), d.x()) * (half_px / len);
            const cv::Point quad[4] = {fixed(a + n), fixed(b + n), fixed(b - n), fixed(a - n)};
            cv::fillConvexPoly(mask, quad, 4, cv::Scalar(255), cv::LINE_8, kShift);
        }
        // Round joints and ends: a disc at each segment end (drawn twice at inner joints, which is harmless).
        const int radius = static_cast<int>(std::lround(half_px * kOne));
        cv::circle(mask, fixed(a), radius, cv::Scalar(255), cv::FILLED, cv::LINE_8, kShift);
        cv::circle(mask, fixed(b), radius, cv::Scalar(255), cv::FILLED, cv::LINE_8, kShift);
    }
}

cv::Mat render_road_mask(const RoadNetwork& network, const geo::TileGeometry& tile, const MaskConfig& config) {
    cv::Mat mask;
    render_road_mask(network, tile, config, mask);
    return mask;
}

cv::Matx23d tile_to_mosaic_affine(const geo::TileGeometry& tile, const Mosaic& mosaic) {
    // Index position (col, row) is continuous pixel (col + 0.5, row + 0.5) in both images. The map is affine, so
    // its value at the origin and its two unit steps determine it.
    auto map = [&](double col, double row) {
        return Eigen::Vector2d(mosaic.local_to_pixel(tile.pixel_to_local(col + 0.5, row + 0.5)).array() - 0.5);
    };
    const Eigen::Vector2d o = map(0.0, 0.0), ex = map(1.0, 0.0) - o, ey = map(0.0, 1.0) - o;
    return {ex.x(), ey.x(), o.x(), ex.y(), ey.y(), o.y()};
}

bool crop_tile(const Mosaic& mosaic, const geo::TileGeometry& tile, cv::Mat& out) {
    if (mosaic.image.empty() || !(mosaic.gsd_m_per_px > 0.0)) {
        std::ostringstream os;
        os << "crop_tile: empty mosaic or gsd " << mosaic.gsd_m_per_px << " m/px";
        throw Error(os.str());
    }
    cv::warpAffine(mosaic.image, out, cv::Mat(tile_to_mosaic_affine(tile, mosaic)),
                   cv::Size(tile.width_px, tile.height_px), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                   cv::BORDER_CONSTANT, cv::Scalar::all(0));
    // Complete when every tile corner lies inside the mosaic (the footprint is convex, the mosaic a rectangle).
    for (const auto& [u, v] : {std::pair{0.0, 0.0},
                               {1.0 * tile.width_px, 0.0},
                               {0.0, 1.0 * tile.height_px},
                               {1.0 * tile.width_px, 1.0 * tile.height_px}}) {
        const Eigen::Vector2d m = mosaic.local_to_pixel(tile.pixel_to_local(u, v));
        if (m.x() < 0.0 || m.y() < 0.0 || m.x() > mosaic.image.cols || m.y() > mosaic.image.rows) return false;
    }
    return true;
}

TilePreparer::TilePreparer(const RoadNetwork& network, const Mosaic& mosaic, MaskConfig mask)
    : network_(network), mosaic_(mosaic), mask_(mask) {
    if (mosaic.image.type() != CV_8UC3) {
        throw Error("TilePreparer: the mosaic must be CV_8UC3 RGB, got OpenCV type " +
                    std::to_string(mosaic.image.type()));
    }
}

void TilePreparer::prepare(const TileSpec& spec, std::size_t index, PreparedTile& out) const {
    out.index = index;
    out.spec = spec;
    out.imagery_complete = crop_tile(mosaic_, spec.geometry, out.image);
    render_road_mask(network_, spec.geometry, mask_, out.mask);
    // In place: the mask is 0 or 255, so AND-ing each channel with it zeroes exactly the non-road pixels.
    const int rows = out.image.rows, cols = out.image.cols;
    for (int r = 0; r < rows; ++r) {
        std::uint8_t* px = out.image.ptr<std::uint8_t>(r);
        const std::uint8_t* m = out.mask.ptr<std::uint8_t>(r);
        for (int c = 0; c < cols; ++c) {
            px[3 * c] &= m[c];
            px[3 * c + 1] &= m[c];
            px[3 * c + 2] &= m[c];
        }
    }
    out.fit = fit_road_shape(network_.roads.at(spec.road), spec);
    for (int i = 0; i < 3; ++i) out.coeffs[static_cast<std::size_t>(i)] = static_cast<float>(out.fit.coeffs[i]);
}

PreparedTile TilePreparer::prepare(const TileSpec& spec, std::size_t index) const {
    PreparedTile t;
    prepare(spec, index, t);
    return t;
}

}  // namespace host::tiling
