#include "host/tiling/tiles.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace host::tiling {

double road_heading_rad(const LocalRoad& road, double s_m, double half_window_m) {
    const Eigen::Vector2d a = road.point_at(s_m - half_window_m);
    const Eigen::Vector2d b = road.point_at(s_m + half_window_m);
    Eigen::Vector2d d = b - a;
    if (d.norm() < 1e-6 && road.points_local.size() >= 2) {
        // A closed loop shorter than the window: fall back to the first segment's direction.
        d = road.points_local[1] - road.points_local[0];
    }
    return std::atan2(d.y(), d.x());
}

std::vector<TileSpec> place_tiles(const RoadNetwork& network, const TilingConfig& config) {
    if (!(config.stride_m > 0.0) || config.tile_px <= 0 || !(config.gsd_m_per_px > 0.0)) {
        std::ostringstream os;
        os << "tiling config: stride_m, tile_px and gsd_m_per_px must be > 0 (got " << config.stride_m << ", "
           << config.tile_px << ", " << config.gsd_m_per_px << ")";
        throw Error(os.str());
    }
    std::vector<TileSpec> tiles;
    for (std::size_t ri = 0; ri < network.roads.size(); ++ri) {
        const LocalRoad& road = network.roads[ri];
        if (road.points_local.size() < 2) continue;
        const double length = road.length_m;
        const auto n = static_cast<std::size_t>(std::floor(length / config.stride_m)) + 1;
        const double offset = 0.5 * (length - static_cast<double>(n - 1) * config.stride_m);
        for (std::size_t k = 0; k < n; ++k) {
            TileSpec t;
            t.road = ri;
            t.s_m = offset + static_cast<double>(k) * config.stride_m;
            t.road_heading_rad = road_heading_rad(road, t.s_m, config.heading_half_window_m);
            t.geometry.centre_local = road.point_at(t.s_m);
            t.geometry.heading_rad = config.orientation == Orientation::kRoadAligned ? t.road_heading_rad : 0.0;
            t.geometry.width_px = t.geometry.height_px = config.tile_px;
            t.geometry.gsd_m_per_px = config.gsd_m_per_px;
            tiles.push_back(t);
        }
    }
    return tiles;
}

RoadFit fit_quadratic(std::span<const Eigen::Vector2d> pts) {
    RoadFit fit;
    fit.num_points = static_cast<int>(pts.size());
    if (pts.empty()) return fit;
    double xmin = pts[0].x(), xmax = xmin, ymin = pts[0].y(), ymax = ymin;
    for (const auto& p : pts) {
        xmin = std::min(xmin, p.x());
        xmax = std::max(xmax, p.x());
        ymin = std::min(ymin, p.y());
        ymax = std::max(ymax, p.y());
    }
    const double xspan = xmax - xmin;
    fit.steep = xspan < ymax - ymin;
    // A quadratic needs its points spread in x: over less than 10% of the tile half-size (3.2 m) the curvature
    // term is noise, so the fit drops to a line; with no spread at all, to the mean offset.
    fit.degree = xspan < 1e-6 ? 0 : (pts.size() < 3 || xspan < 0.1 ? 1 : 2);
    const int m = fit.degree + 1;
    // Normal equations in double: at most 3x3, points are O(1), so they are well conditioned for xspan >= 0.1.
    Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
    Eigen::Vector3d aty = Eigen::Vector3d::Zero();
    for (const auto& p : pts) {
        const Eigen::Vector3d row(1.0, p.x(), p.x() * p.x());
        ata += row * row.transpose();
        aty += row * p.y();
    }
    fit.coeffs.head(m) = ata.topLeftCorner(m, m).ldlt().solve(aty.head(m));
    double ss = 0.0;
    for (const auto& p : pts) {
        const double r = p.y() - (fit.coeffs[0] + fit.coeffs[1] * p.x() + fit.coeffs[2] * p.x() * p.x());
        ss += r * r;
    }
    fit.rms_residual = std::sqrt(ss / static_cast<double>(pts.size()));
    return fit;
}

RoadFit fit_road_shape(const LocalRoad& road, const TileSpec& tile) {
    const geo::TileGeometry& g = tile.geometry;
    const double half_m = 0.5 * g.width_m();
    const double c = std::cos(g.heading_rad), s = std::sin(g.heading_rad);
    // Normalized tile coordinates of a local point: the rotation of TileGeometry::local_to_pixel, in half-sizes.
    auto to_tile = [&](const Eigen::Vector2d& p) {
        const Eigen::Vector2d d = p - g.centre_local;
        return Eigen::Vector2d((d.x() * c + d.y() * s) / half_m, (-d.x() * s + d.y() * c) / (0.5 * g.height_m()));
    };
    auto inside = [](const Eigen::Vector2d& q) { return std::abs(q.x()) <= 1.0 && std::abs(q.y()) <= 1.0; };

    const auto& ss = road.samples_s_m;
    if (ss.empty()) return {};
    // The sample nearest the centre's arc length starts the run; walk both ways while inside the tile.
    const auto it = std::lower_bound(ss.begin(), ss.end(), tile.s_m);
    std::size_t centre = static_cast<std::size_t>(it - ss.begin());
    if (centre == ss.size() || (centre > 0 && tile.s_m - ss[centre - 1] < ss[centre] - tile.s_m)) --centre;

    std::vector<Eigen::Vector2d> pts;
    pts.reserve(2 * static_cast<std::size_t>(g.width_m()) + 8);
    for (std::size_t i = centre + 1; i-- > 0;) {
        const Eigen::Vector2d q = to_tile(road.samples_local[i]);
        if (!inside(q)) break;
        pts.push_back(q);
    }
    std::reverse(pts.begin(), pts.end());
    for (std::size_t i = centre + 1; i < ss.size(); ++i) {
        const Eigen::Vector2d q = to_tile(road.samples_local[i]);
        if (!inside(q)) break;
        pts.push_back(q);
    }
    return fit_quadratic(pts);
}

}  // namespace host::tiling
