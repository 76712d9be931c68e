#pragma once
// The geometry of one network tile: where its pixels lie in the region's local metric frame.
// Shared by tiling (crops), labels (rasterized ground truth) and the mapper (lane image -> lane points), so that
// the three agree to the bit. See docs/DESIGN.md "Tile geometry".
#include <Eigen/Core>
#include <cmath>

namespace host::geo {

// Pixel coordinates are continuous: (0, 0) is the top-left corner of the top-left pixel, the centre of pixel
// (col, row) is (col + 0.5, row + 0.5); u grows to the right, v grows down the image.
// The tile's +u axis points along heading_rad (counter-clockwise from local +x = east); the image's "up"
// (-v) points 90 degrees counter-clockwise from it. heading_rad = 0 is a north-up, east-right tile.
struct TileGeometry {
    Eigen::Vector2d centre_local = Eigen::Vector2d::Zero();  // metres, the tile centre (u = W/2, v = H/2)
    double heading_rad = 0.0;
    int width_px = 256;
    int height_px = 256;
    double gsd_m_per_px = 0.25;

    // The paper's image-to-point equation (with its "cos twice" typo resolved): a rotation of the pixel's
    // offset from the tile centre by heading_rad.
    Eigen::Vector2d pixel_to_local(double u, double v) const {
        const double du_m = (u - 0.5 * width_px) * gsd_m_per_px;
        const double dv_m = (0.5 * height_px - v) * gsd_m_per_px;
        const double c = std::cos(heading_rad), s = std::sin(heading_rad);
        return {centre_local.x() + du_m * c - dv_m * s, centre_local.y() + du_m * s + dv_m * c};
    }
    // Centre of pixel (col, row).
    Eigen::Vector2d pixel_centre_to_local(int col, int row) const { return pixel_to_local(col + 0.5, row + 0.5); }

    // Inverse of pixel_to_local.
    Eigen::Vector2d local_to_pixel(const Eigen::Vector2d& p_local) const {
        const Eigen::Vector2d d = p_local - centre_local;
        const double c = std::cos(heading_rad), s = std::sin(heading_rad);
        const double du_m = d.x() * c + d.y() * s;
        const double dv_m = -d.x() * s + d.y() * c;
        return {du_m / gsd_m_per_px + 0.5 * width_px, 0.5 * height_px - dv_m / gsd_m_per_px};
    }

    double width_m() const { return width_px * gsd_m_per_px; }
    double height_m() const { return height_px * gsd_m_per_px; }
};

}  // namespace host::geo
