#include "host/imagery/imagery.h"

namespace host::imagery {

OutputGrid OutputGrid::local_rect(const geo::LocalFrame& frame, const Eigen::Vector2d& top_left_local,
                                  double gsd_m_per_px, int width_px, int height_px) {
    OutputGrid g;
    g.width_px = width_px;
    g.height_px = height_px;
    g.gsd_m_per_px = gsd_m_per_px;
    // The frame is copied into the function: a grid stays valid after the caller's frame is gone.
    g.to_wgs84 = [frame, top_left_local, gsd_m_per_px](const Eigen::Vector2d& px) {
        return frame.to_wgs84({top_left_local.x() + px.x() * gsd_m_per_px, top_left_local.y() - px.y() * gsd_m_per_px});
    };
    return g;
}

OutputGrid OutputGrid::local_tile(const geo::LocalFrame& frame, const geo::TileGeometry& tile) {
    OutputGrid g;
    g.width_px = tile.width_px;
    g.height_px = tile.height_px;
    g.gsd_m_per_px = tile.gsd_m_per_px;
    g.to_wgs84 = [frame, tile](const Eigen::Vector2d& px) {
        return frame.to_wgs84(tile.pixel_to_local(px.x(), px.y()));
    };
    return g;
}

OutputGrid OutputGrid::web_mercator_tile(int zoom, int x, int y) {
    constexpr int kTile_px = 256;
    OutputGrid g;
    g.width_px = kTile_px;
    g.height_px = kTile_px;
    const Eigen::Vector2d origin(double(x) * kTile_px, double(y) * kTile_px);
    const geo::LatLon centre = geo::web_mercator::from_pixel(origin + Eigen::Vector2d::Constant(kTile_px / 2.0), zoom);
    g.gsd_m_per_px = geo::web_mercator::ground_m_per_px(centre.lat_deg, zoom);
    g.to_wgs84 = [origin, zoom](const Eigen::Vector2d& px) { return geo::web_mercator::from_pixel(origin + px, zoom); };
    return g;
}

}  // namespace host::imagery
