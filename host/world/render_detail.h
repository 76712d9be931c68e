#pragma once
// Internal to host/world: the per-tile drawing context shared by the renderer's passes.
#include <opencv2/core.hpp>
#include <vector>

#include "host/geo/tile.h"
#include "host/world/render.h"

namespace host::world::detail {

// Periodic value-noise textures, sampled in local-frame metres so that neighbouring tiles (and a mosaic) agree.
struct NoiseTexture {
    cv::Mat texels;  // CV_8U, periodic
    cv::Mat tiled;   // texels repeated 6 x 6: tiles sample it without OpenCV's slow wrapped borders
    double texel_m = 0.1;
};
NoiseTexture bake_noise(int size_px, int base_cells, int octaves, double persistence, double texel_m,
                        std::uint64_t seed);

// Where a tile lies, and its noise sampled on its pixels.
struct TileCtx {
    geo::TileGeometry g;
    int pad = 0;             // the padded canvas extends pad px on every side of the tile (for sidewalks near its edge)
    Eigen::Vector2d lo, hi;  // local box of the padded canvas
    cv::Mat fine, mid, low;  // CV_8U noise on the tile's pixels

    // OpenCV fixed-point pixel (4 fractional bits) of a local point on the tile (pad = 0) or padded canvas.
    cv::Point px(const Eigen::Vector2d& p_local, int pad_px = 0) const {
        const Eigen::Vector2d q = g.local_to_pixel(p_local);
        return {static_cast<int>(std::lround((q.x() - 0.5 + pad_px) * 16)),
                static_cast<int>(std::lround((q.y() - 0.5 + pad_px) * 16))};
    }
    std::vector<cv::Point> pts(const std::vector<Eigen::Vector2d>& poly, int pad_px = 0) const {
        std::vector<cv::Point> out;
        out.reserve(poly.size());
        for (const auto& p : poly) out.push_back(px(p, pad_px));
        return out;
    }
    double m_to_px(double m) const { return m / g.gsd_m_per_px; }
};

constexpr int kShift = 4;  // fractional bits of every OpenCV drawing call

void fill(cv::Mat& img, const std::vector<cv::Point>& pts, const cv::Scalar& colour);
// The shadow vector (metres of ground shift per metre of height), opposite the sun.
Eigen::Vector2d shadow_per_m(const Style& st);

// Shadows of every object into `shadow` (CV_8U, tile size).
void draw_shadows(const Scene& sc, const TileCtx& c, cv::Mat& shadow);
// Vehicles into the RGB tile.
void draw_vehicles(const Scene& sc, const TileCtx& c, cv::Mat& rgb);
// Overpasses, trees and buildings into the RGB tile (they occlude the road).
void draw_above(const Scene& sc, const TileCtx& c, cv::Mat& rgb);

}  // namespace host::world::detail
