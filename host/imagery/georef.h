#pragma once
// Internal to host/imagery: GDAL/OGR at the module edge. A raster's CRS + geotransform as a WGS84 <-> source
// pixel mapping, CRS parsing, and GDAL's error reporting turned into Error messages.
#include "host/imagery/imagery.h"

#include <ogr_spatialref.h>

#include <memory>
#include <string>

namespace host::imagery::detail {

// GDALAllRegister, once per process.
void gdal_init();

// The drivers our sources let GDAL open a file with (GDALDataset::Open's allowed list, null-terminated): image
// formats only. GDAL's other raster drivers probe hostile bytes too, and some allocate what a header claims while
// opening, before any check of ours: CTable2 (a PROJ grid format) allocated 1.7-1.8 GB for 151-300 bytes (found
// by tests/fuzz, fuzz_image and fuzz_geotiff).
extern const char* const kImageDrivers[];

// Silences GDAL's stderr reporting for a scope; last() is the latest message, for Error texts.
class QuietGdalErrors {
public:
    QuietGdalErrors();
    ~QuietGdalErrors();
    QuietGdalErrors(const QuietGdalErrors&) = delete;
    QuietGdalErrors& operator=(const QuietGdalErrors&) = delete;
    static std::string last();
};

// "EPSG:31256", a PROJ string, WKT, or anything OGRSpatialReference::SetFromUserInput takes (without network or
// file access). Throws Error naming `file` when it is not a CRS.
OGRSpatialReference parse_crs(const std::string& text, const std::string& file);

// "EPSG:31256 (MGI / Austria GK East)", or the CRS's name when it has no authority code.
std::string crs_label(const OGRSpatialReference& crs);

// A raster's georeferencing. Both CRSs use OAMS_TRADITIONAL_GIS_ORDER (longitude/easting first) whatever the
// authority's axis order. Not thread-safe (OGR transformations are not): callers hold their source's mutex.
class GeoReference {
public:
    // Throws Error naming `file` when the geotransform is degenerate or OGR cannot transform WGS84 to crs.
    GeoReference(const OGRSpatialReference& crs, const GeoTransform& gt, std::string file);

    // Continuous source pixel (origin at the top-left corner of the top-left pixel); NaN when OGR fails.
    Eigen::Vector2d pixel_of(const geo::LatLon& p) const;
    geo::LatLon wgs84_of(const Eigen::Vector2d& px) const;
    // The WGS84 box around the raster's outline (16 points per edge: edges of a projected raster bend in WGS84).
    Bounds footprint(int width_px, int height_px) const;
    const std::string& crs_label() const { return crs_label_; }
    const GeoTransform& geotransform() const { return gt_; }

private:
    struct CtDeleter {
        void operator()(OGRCoordinateTransformation* ct) const { OGRCoordinateTransformation::DestroyCT(ct); }
    };
    std::string file_;
    std::string crs_label_;
    GeoTransform gt_{}, inv_{};
    std::unique_ptr<OGRCoordinateTransformation, CtDeleter> to_file_, to_wgs84_;
};

}  // namespace host::imagery::detail
