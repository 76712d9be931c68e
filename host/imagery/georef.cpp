#include "host/imagery/georef.h"

#include <cpl_error.h>
#include <gdal.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <mutex>

namespace host::imagery::detail {
namespace {

OGRSpatialReference wgs84_traditional() {
    OGRSpatialReference srs;
    srs.SetWellKnownGeogCS("WGS84");
    srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    return srs;
}

}  // namespace

const char* const kImageDrivers[] = {"PNG", "JPEG", "GTiff", "GIF", "BMP", "WEBP", "JP2OpenJPEG", "PNM", nullptr};

void gdal_init() {
    static std::once_flag once;
    std::call_once(once, [] { GDALAllRegister(); });
}

QuietGdalErrors::QuietGdalErrors() {
    CPLPushErrorHandler(CPLQuietErrorHandler);
    CPLErrorReset();
}
QuietGdalErrors::~QuietGdalErrors() { CPLPopErrorHandler(); }
std::string QuietGdalErrors::last() {
    const char* msg = CPLGetLastErrorMsg();
    std::string s = msg != nullptr ? msg : "";
    std::replace(s.begin(), s.end(), '\n', ' ');  // messages are one line
    return s.empty() ? "no detail from GDAL" : s;
}

OGRSpatialReference parse_crs(const std::string& text, const std::string& file) {
    gdal_init();
    QuietGdalErrors quiet;
    OGRSpatialReference srs;
    if (text.empty() ||
        srs.SetFromUserInput(text.c_str(), OGRSpatialReference::SET_FROM_USER_INPUT_LIMITATIONS_get()) != OGRERR_NONE ||
        srs.IsEmpty())
        throw Error(file + ": unknown CRS \"" + text + "\" (" + QuietGdalErrors::last() + ")");
    return srs;
}

std::string crs_label(const OGRSpatialReference& crs) {
    const char* name = crs.GetName();
    const char* auth = crs.GetAuthorityName(nullptr);
    const char* code = crs.GetAuthorityCode(nullptr);
    std::string label = (auth != nullptr && code != nullptr) ? std::string(auth) + ":" + code : std::string();
    if (name != nullptr) label += label.empty() ? std::string(name) : " (" + std::string(name) + ")";
    return label.empty() ? "unnamed CRS" : label;
}

GeoReference::GeoReference(const OGRSpatialReference& crs, const GeoTransform& gt, std::string file)
    : file_(std::move(file)), crs_label_(detail::crs_label(crs)), gt_(gt) {
    if (GDALInvGeoTransform(gt_.data(), inv_.data()) == 0)
        throw Error(file_ + ": degenerate geotransform (pixel size 0)");
    QuietGdalErrors quiet;
    // A geocentric CRS is no map of the ground; one dressed as geographic (a GeoTIFF's keys naming EPSG:4368,
    // "REGVEN (geocentric)", with degrees) crashed PROJ 9.1 in OGRCreateCoordinateTransformation (found by tests/fuzz,
    // fuzz_geotiff: SEGV in ObjectUsage::domains). Refused by the CRS itself and by the EPSG code it names.
    const char* authority = crs.GetAuthorityName(nullptr);
    const char* code = crs.GetAuthorityCode(nullptr);
    OGRSpatialReference named;
    if (crs.IsGeocentric() || (authority != nullptr && code != nullptr && std::string(authority) == "EPSG" &&
                               named.importFromEPSG(std::atoi(code)) == OGRERR_NONE && named.IsGeocentric()))
        throw Error(file_ + ": a geocentric CRS (" + crs_label_ + "), not a map projection or geographic CRS");
    OGRSpatialReference file_crs(crs);
    file_crs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    const OGRSpatialReference wgs84 = wgs84_traditional();
    to_file_.reset(OGRCreateCoordinateTransformation(&wgs84, &file_crs));
    to_wgs84_.reset(OGRCreateCoordinateTransformation(&file_crs, &wgs84));
    if (!to_file_ || !to_wgs84_)
        throw Error(file_ + ": cannot transform between WGS84 and " + crs_label_ + " (" + QuietGdalErrors::last() +
                    ")");
}

Eigen::Vector2d GeoReference::pixel_of(const geo::LatLon& p) const {
    double x = p.lon_deg, y = p.lat_deg;
    if (!to_file_->Transform(1, &x, &y)) return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
    Eigen::Vector2d px;
    GDALApplyGeoTransform(const_cast<double*>(inv_.data()), x, y, &px.x(), &px.y());
    return px;
}

geo::LatLon GeoReference::wgs84_of(const Eigen::Vector2d& px) const {
    double x = 0.0, y = 0.0;
    GDALApplyGeoTransform(const_cast<double*>(gt_.data()), px.x(), px.y(), &x, &y);
    if (!to_wgs84_->Transform(1, &x, &y))
        throw Error(file_ + ": cannot transform pixel (" + std::to_string(px.x()) + ", " + std::to_string(px.y()) +
                    ") to WGS84");
    return {y, x};
}

Bounds GeoReference::footprint(int width_px, int height_px) const {
    constexpr int kPerEdge = 16;
    Bounds b{90.0, 540.0, -90.0, -540.0};
    const auto add = [&](double c, double r) {
        const geo::LatLon p = wgs84_of({c, r});
        b.min_lat_deg = std::min(b.min_lat_deg, p.lat_deg);
        b.max_lat_deg = std::max(b.max_lat_deg, p.lat_deg);
        b.min_lon_deg = std::min(b.min_lon_deg, p.lon_deg);
        b.max_lon_deg = std::max(b.max_lon_deg, p.lon_deg);
    };
    for (int i = 0; i <= kPerEdge; ++i) {
        const double t = double(i) / kPerEdge;
        add(t * width_px, 0.0);
        add(t * width_px, height_px);
        add(0.0, t * height_px);
        add(width_px, t * height_px);
    }
    return b;
}

}  // namespace host::imagery::detail
