#include "host/geo/geo.h"

#include <GeographicLib/Constants.hpp>
#include <GeographicLib/Geodesic.hpp>
#include <GeographicLib/TransverseMercator.hpp>

#include <cmath>
#include <sstream>

namespace host::geo {
namespace {

const GeographicLib::TransverseMercator& unit_tm() {
    // k0 = 1: the local frame is true to scale at its origin.
    static const GeographicLib::TransverseMercator tm(GeographicLib::Constants::WGS84_a(),
                                                      GeographicLib::Constants::WGS84_f(), 1.0);
    return tm;
}

void check_latlon(const LatLon& p) {
    if (!std::isfinite(p.lat_deg) || !std::isfinite(p.lon_deg) || std::abs(p.lat_deg) > 90.0 ||
        std::abs(p.lon_deg) > 540.0) {
        std::ostringstream os;
        os << "invalid WGS84 coordinate (lat " << p.lat_deg << ", lon " << p.lon_deg << ")";
        throw Error(os.str());
    }
}

}  // namespace

std::string Crs::proj_string() const {
    std::ostringstream os;
    os.precision(12);
    os << "+proj=tmerc +lat_0=" << origin.lat_deg << " +lon_0=" << origin.lon_deg
       << " +k=1 +x_0=0 +y_0=0 +ellps=WGS84 +units=m +no_defs";
    return os.str();
}

LocalFrame::LocalFrame(LatLon origin) {
    check_latlon(origin);
    if (std::abs(origin.lat_deg) > 84.0) throw Error("local frame: origin latitude beyond 84 degrees");
    crs_.origin = origin;
    double x = 0.0;
    unit_tm().Forward(origin.lon_deg, origin.lat_deg, origin.lon_deg, x, y0_m_);
}

Eigen::Vector2d LocalFrame::to_local(const LatLon& p) const {
    check_latlon(p);
    double x = 0.0, y = 0.0;
    unit_tm().Forward(crs_.origin.lon_deg, p.lat_deg, p.lon_deg, x, y);
    return {x, y - y0_m_};
}

LatLon LocalFrame::to_wgs84(const Eigen::Vector2d& p_local) const {
    if (!p_local.allFinite()) throw Error("local frame: non-finite local coordinate");
    LatLon out;
    unit_tm().Reverse(crs_.origin.lon_deg, p_local.x(), p_local.y() + y0_m_, out.lat_deg, out.lon_deg);
    return out;
}

double LocalFrame::convergence_rad(const LatLon& p) const {
    double x = 0.0, y = 0.0, gamma_deg = 0.0, k = 0.0;
    unit_tm().Forward(crs_.origin.lon_deg, p.lat_deg, p.lon_deg, x, y, gamma_deg, k);
    return gamma_deg * M_PI / 180.0;
}

double geodesic_distance_m(const LatLon& a, const LatLon& b) {
    check_latlon(a);
    check_latlon(b);
    double s12 = 0.0;
    GeographicLib::Geodesic::WGS84().Inverse(a.lat_deg, a.lon_deg, b.lat_deg, b.lon_deg, s12);
    return s12;
}

}  // namespace host::geo
