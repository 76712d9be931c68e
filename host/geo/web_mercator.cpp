#include "host/geo/geo.h"

#include <cmath>

namespace host::geo::web_mercator {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kMaxLat_deg = 85.0511287798066;
double world_px(int zoom) { return 256.0 * std::ldexp(1.0, zoom); }
}  // namespace

Eigen::Vector2d forward(const LatLon& p) {
    if (std::abs(p.lat_deg) > kMaxLat_deg) throw Error("Web Mercator: latitude beyond 85.05 degrees");
    const double x = kEarthRadius_m * p.lon_deg * kPi / 180.0;
    const double y = kEarthRadius_m * std::log(std::tan(kPi / 4.0 + p.lat_deg * kPi / 360.0));
    return {x, y};
}

LatLon reverse(const Eigen::Vector2d& xy_m) {
    LatLon out;
    out.lon_deg = xy_m.x() / kEarthRadius_m * 180.0 / kPi;
    out.lat_deg = (2.0 * std::atan(std::exp(xy_m.y() / kEarthRadius_m)) - kPi / 2.0) * 180.0 / kPi;
    return out;
}

Eigen::Vector2d to_pixel(const LatLon& p, int zoom) {
    const Eigen::Vector2d m = forward(p);
    const double half = kPi * kEarthRadius_m;
    const double s = world_px(zoom) / (2.0 * half);
    return {(m.x() + half) * s, (half - m.y()) * s};
}

LatLon from_pixel(const Eigen::Vector2d& px, int zoom) {
    const double half = kPi * kEarthRadius_m;
    const double s = world_px(zoom) / (2.0 * half);
    return reverse({px.x() / s - half, half - px.y() / s});
}

double ground_m_per_px(double lat_deg, int zoom) {
    return 2.0 * kPi * kEarthRadius_m * std::cos(lat_deg * kPi / 180.0) / world_px(zoom);
}

int zoom_for_gsd(double lat_deg, double gsd_m_per_px) {
    if (!(gsd_m_per_px > 0.0)) throw Error("Web Mercator: GSD must be positive");
    for (int z = 0; z <= 24; ++z)
        if (ground_m_per_px(lat_deg, z) <= gsd_m_per_px * (1.0 + 1e-9)) return z;
    return 24;
}

}  // namespace host::geo::web_mercator
