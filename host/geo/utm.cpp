#include "host/geo/geo.h"

#include <GeographicLib/Constants.hpp>
#include <GeographicLib/TransverseMercator.hpp>
#include <GeographicLib/UTMUPS.hpp>

#include <cmath>
#include <map>
#include <sstream>

namespace host::geo {

UtmPoint to_utm(const LatLon& p, int zone) {
    UtmPoint out;
    try {
        GeographicLib::UTMUPS::Forward(p.lat_deg, p.lon_deg, out.zone, out.northp, out.easting_m, out.northing_m,
                                       zone < 0 ? GeographicLib::UTMUPS::STANDARD : zone);
    } catch (const GeographicLib::GeographicErr& e) { throw Error(std::string("UTM forward: ") + e.what()); }
    return out;
}

LatLon from_utm(const UtmPoint& p) {
    LatLon out;
    try {
        GeographicLib::UTMUPS::Reverse(p.zone, p.northp, p.easting_m, p.northing_m, out.lat_deg, out.lon_deg);
    } catch (const GeographicLib::GeographicErr& e) { throw Error(std::string("UTM reverse: ") + e.what()); }
    return out;
}

namespace {
GeographicLib::TransverseMercator make_tm(const TmercParams& t) {
    return GeographicLib::TransverseMercator(GeographicLib::Constants::WGS84_a(), GeographicLib::Constants::WGS84_f(),
                                             t.k0);
}
}  // namespace

Eigen::Vector2d tmerc_forward(const TmercParams& t, const LatLon& p) {
    const auto tm = make_tm(t);
    double x = 0, y = 0, x0 = 0, y0 = 0;
    tm.Forward(t.lon0_deg, t.lat0_deg, t.lon0_deg, x0, y0);
    tm.Forward(t.lon0_deg, p.lat_deg, p.lon_deg, x, y);
    return {x + t.false_easting_m, y - y0 + t.false_northing_m};
}

LatLon tmerc_reverse(const TmercParams& t, const Eigen::Vector2d& xy_m) {
    const auto tm = make_tm(t);
    double x0 = 0, y0 = 0;
    tm.Forward(t.lon0_deg, t.lat0_deg, t.lon0_deg, x0, y0);
    LatLon out;
    tm.Reverse(t.lon0_deg, xy_m.x() - t.false_easting_m, xy_m.y() - t.false_northing_m + y0, out.lat_deg, out.lon_deg);
    return out;
}

TmercParams parse_proj_tmerc(const std::string& proj) {
    std::map<std::string, std::string> kv;
    std::istringstream is(proj);
    std::string tok;
    while (is >> tok) {
        if (tok.empty() || tok[0] != '+') continue;
        const auto eq = tok.find('=');
        if (eq == std::string::npos)
            kv[tok.substr(1)] = "";
        else
            kv[tok.substr(1, eq - 1)] = tok.substr(eq + 1);
    }
    auto num = [&](const char* key, double dflt) {
        auto it = kv.find(key);
        if (it == kv.end()) return dflt;
        try {
            return std::stod(it->second);
        } catch (const std::exception&) {
            throw Error("proj string: bad value for +" + std::string(key) + " in '" + proj + "'");
        }
    };
    TmercParams t;
    const std::string kind = kv.count("proj") ? kv["proj"] : "";
    if (kind == "tmerc") {
        t.lat0_deg = num("lat_0", 0.0);
        t.lon0_deg = num("lon_0", 0.0);
        t.k0 = kv.count("k") ? num("k", 1.0) : num("k_0", 1.0);
        t.false_easting_m = num("x_0", 0.0);
        t.false_northing_m = num("y_0", 0.0);
    } else if (kind == "utm") {
        // Checked as a double: casting 1e83 to int is undefined (found by tests/fuzz, fuzz_apollo).
        const double zone_number = num("zone", 0);
        if (!(zone_number >= 1.0 && zone_number < 61.0))
            throw Error("proj string: UTM zone missing or out of range in '" + proj + "'");
        const int zone = static_cast<int>(zone_number);
        t.lon0_deg = -183.0 + 6.0 * zone;
        t.k0 = 0.9996;
        t.false_easting_m = 500000.0;
        t.false_northing_m = kv.count("south") ? 10000000.0 : 0.0;
    } else {
        throw Error("proj string: only +proj=tmerc and +proj=utm are supported, got '" + proj + "'");
    }
    // GeographicLib throws its own GeographicErr for these (found by tests/fuzz, fuzz_opendrive: k=0).
    if (!(t.k0 > 0.0 && std::isfinite(t.k0)) || !(std::abs(t.lat0_deg) <= 90.0) || !std::isfinite(t.lon0_deg) ||
        !std::isfinite(t.false_easting_m) || !std::isfinite(t.false_northing_m))
        throw Error("proj string: scale factor, origin or false easting/northing out of range in '" + proj + "'");
    return t;
}

}  // namespace host::geo
