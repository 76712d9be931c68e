#pragma once
// Geodesy for the whole project: WGS84, the local metric frame of a region, UTM, Web Mercator.
// GeographicLib is used only inside host/geo; its exceptions are translated to geo::Error here.
#include <Eigen/Core>
#include <stdexcept>
#include <string>

namespace host::geo {

class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

struct LatLon {
    double lat_deg = 0.0;
    double lon_deg = 0.0;
};

// Describes the coordinate reference system of a product, carried with every map and tile.
// kind "local-tm": a transverse Mercator centred on (origin), scale 1 at the origin, x east, y north, metres.
struct Crs {
    std::string kind = "local-tm";
    LatLon origin;
    // A PROJ string that reproduces the frame in other tools (QGIS, pyproj).
    std::string proj_string() const;
};

// The local metric frame of a region. A transverse Mercator projection centred on the region's origin:
// conformal (tile orientations and road headings are true angles) with scale error below 2e-6 within 12 km
// of the origin, which is below 2 mm per 1 km; see docs/DESIGN.md "Local frame".
class LocalFrame {
public:
    explicit LocalFrame(LatLon origin);

    // WGS84 -> local metres (x east, y north).
    Eigen::Vector2d to_local(const LatLon& p) const;
    // Local metres -> WGS84.
    LatLon to_wgs84(const Eigen::Vector2d& p_local) const;
    // Grid convergence is zero on the central meridian; elsewhere north differs from +y by this angle.
    double convergence_rad(const LatLon& p) const;

    const LatLon& origin() const { return crs_.origin; }
    const Crs& crs() const { return crs_; }

private:
    Crs crs_;
    double y0_m_ = 0.0;  // northing of the origin latitude on the central meridian
};

// UTM / UPS through GeographicLib. zone < 0 picks the standard zone of the point.
struct UtmPoint {
    int zone = 0;
    bool northp = true;
    double easting_m = 0.0;
    double northing_m = 0.0;
};
UtmPoint to_utm(const LatLon& p, int zone = -1);
LatLon from_utm(const UtmPoint& p);

// A general transverse Mercator (as OpenDRIVE geoReference "+proj=tmerc" strings give it).
struct TmercParams {
    double lat0_deg = 0.0;
    double lon0_deg = 0.0;
    double k0 = 1.0;
    double false_easting_m = 0.0;
    double false_northing_m = 0.0;
};
Eigen::Vector2d tmerc_forward(const TmercParams& t, const LatLon& p);
LatLon tmerc_reverse(const TmercParams& t, const Eigen::Vector2d& xy_m);
// Parses "+proj=tmerc +lat_0=.. +lon_0=.. +k=.. +x_0=.. +y_0=.." (also "+proj=utm +zone=N [+south]").
TmercParams parse_proj_tmerc(const std::string& proj);

// Web Mercator (EPSG:3857) and slippy-map tiles.
namespace web_mercator {
constexpr double kEarthRadius_m = 6378137.0;
// Projected metres.
Eigen::Vector2d forward(const LatLon& p);
LatLon reverse(const Eigen::Vector2d& xy_m);
// Global pixel coordinates at zoom z (256 px tiles), x right, y down, origin at the north-west corner.
Eigen::Vector2d to_pixel(const LatLon& p, int zoom);
LatLon from_pixel(const Eigen::Vector2d& px, int zoom);
// Ground metres per pixel at latitude lat (Web Mercator scale 1/cos(lat)).
double ground_m_per_px(double lat_deg, int zoom);
// The smallest zoom whose ground resolution at lat is at least as fine as gsd_m_per_px.
int zoom_for_gsd(double lat_deg, double gsd_m_per_px);
}  // namespace web_mercator

// Great-circle-free helpers used by tests and readers.
double geodesic_distance_m(const LatLon& a, const LatLon& b);

}  // namespace host::geo
